/* VMTK centerlines through VTK: the SimVascular files become one tree each,
 * prepared and tiled into a single 2-manifold surface without
 * self-intersections; trees written as VMTK .vtp read back the same. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "tubetree/modules.h"

#include <stdio.h>
#include <string.h>

static size_t leaves(const tt_tree *t)
{
    size_t n = 0;
    for (size_t i = 0; i < tt_tree_segment_count(t); i++)
        n += tt_tree_segments(t)[i].first_child < 0;
    return n;
}

static int mesh_file(tt_context *ctx, const char *rel, size_t want_leaves)
{
    const char *path = tt_test_shared(rel);
    if (!path)
        SKIP("%s absent (../shared/data not beside the checkout)", rel);
    char p[4096];
    snprintf(p, sizeof p, "%s", path);
    tt_tree *t, *q;
    CHECK_OK(ctx, tt_vmtk_read(ctx, p, NULL, 0, &t));
    CHECK_EQ(tt_tree_component_count(t), 1);
    if (want_leaves)
        CHECK(leaves(t) >= want_leaves);
    tt_tree_scale(t, 10); /* cm -> mm */
    tt_prepare_stats ps;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &q, &ps));
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_options to;
    tt_tile_options_default(&to);
    CHECK_OK(ctx, tt_tile(ctx, q, &to, &m, NULL));
    tt_check_options co = {1};
    tt_mesh_report rep;
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, &co, &rep));
    printf("%s: %zu segments -> %zu, %zu sections -> %zu, faces %zu, components %zu, "
           "manifold %d, self-intersections %zu\n", rel, ps.segments_in, ps.segments_out,
           ps.sections_in, ps.sections_out, m.face_count, rep.components, rep.manifold,
           rep.self_intersections);
    CHECK(rep.manifold && rep.oriented);
    CHECK_EQ(rep.components, 1);
    CHECK(rep.self_intersections_checked);
    CHECK_EQ(rep.self_intersections, 0);
    tt_mesh_free(&m);
    tt_tree_destroy(q);
    tt_tree_destroy(t);
    return 0;
}

TEST(centerlines_simvascular_demo)
{
    tt_context *ctx = tt_context_create(NULL);
    int r = mesh_file(ctx, "centerlines/simvascular-demo-centerlines.vtp", 2);
    tt_context_destroy(ctx);
    return r;
}

TEST(centerlines_simvascular_rom)
{
    tt_context *ctx = tt_context_create(NULL);
    int r = mesh_file(ctx, "centerlines/simvascular-rom-centerlines.vtp", 0);
    tt_context_destroy(ctx);
    return r;
}

TEST(centerlines_vtp_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t, *u;
    CHECK_OK(ctx, tt_tree_example(ctx, &t));
    char path[4096];
    snprintf(path, sizeof path, "%s/tree.vtp", tt_test_tmpdir());
    CHECK_OK(ctx, tt_vmtk_write(ctx, t, path));
    CHECK_OK(ctx, tt_vmtk_read(ctx, path, NULL, 0, &u));
    CHECK_EQ(tt_tree_segment_count(u), tt_tree_segment_count(t));
    CHECK_EQ(tt_tree_section_count(u), tt_tree_section_count(t));
    CHECK_EQ(leaves(u), leaves(t));
    /* every section comes back (segment order may differ) */
    for (size_t i = 0; i < tt_tree_section_count(t); i++) {
        const tt_section *a = &tt_tree_sections(t)[i];
        int found = 0;
        for (size_t j = 0; j < tt_tree_section_count(u) && !found; j++) {
            const tt_section *b = &tt_tree_sections(u)[j];
            found = fabs(a->c[0] - b->c[0]) + fabs(a->c[1] - b->c[1]) + fabs(a->c[2] - b->c[2]) < 1e-12 &&
                    fabs(a->r - b->r) < 1e-12;
        }
        CHECK_MSG(found, "section %zu not read back", i);
    }
    tt_tree_destroy(u); /* LeakSanitizer: the next reads set u to NULL */
    /* a missing radius array is named, with the arrays the file has */
    CHECK(tt_vmtk_read(ctx, path, "Radius", 0, &u) == TT_ERR_NOT_FOUND);
    CHECK(strstr(tt_context_message(ctx), "MaximumInscribedSphereRadius"));
    CHECK_EQ(tt_vmtk_read(ctx, "/nonexistent/c.vtp", NULL, 0, &u), TT_ERR_IO);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
