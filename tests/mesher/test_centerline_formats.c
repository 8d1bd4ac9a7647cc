/* VMTK-style paths -> tree, and the TubeTK .tre reader. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <string.h>

static size_t children(const tt_tree *t, int32_t s)
{
    size_t n = 0;
    for (int32_t c = tt_tree_segments(t)[s].first_child; c >= 0; c = tt_tree_segments(t)[c].next_sibling)
        n++;
    return n;
}

TEST(paths_split_where_they_part)
{
    tt_context *ctx = tt_context_create(NULL);
    /* three paths from one inlet along z; path 1 leaves at z=5 towards +x,
     * path 2 follows path 1 "nearly" (0.1 off) and leaves it at x=3 towards +y */
    double xyz[3 * 64], r[64];
    size_t off[4], n = 0;
    off[0] = 0;
    for (int i = 0; i <= 10; i++, n++) { xyz[3 * n] = 0; xyz[3 * n + 1] = 0; xyz[3 * n + 2] = i; r[n] = 1; }
    off[1] = n;
    for (int i = 0; i <= 5; i++, n++) { xyz[3 * n] = 0; xyz[3 * n + 1] = 0; xyz[3 * n + 2] = i; r[n] = 1; }
    for (int i = 1; i <= 6; i++, n++) { xyz[3 * n] = i; xyz[3 * n + 1] = 0; xyz[3 * n + 2] = 5; r[n] = 0.8; }
    off[2] = n;
    for (int i = 0; i <= 5; i++, n++) { xyz[3 * n] = 0.1; xyz[3 * n + 1] = 0; xyz[3 * n + 2] = i; r[n] = 1; }
    for (int i = 1; i <= 3; i++, n++) { xyz[3 * n] = i; xyz[3 * n + 1] = 0.1; xyz[3 * n + 2] = 5; r[n] = 0.8; }
    for (int i = 1; i <= 4; i++, n++) { xyz[3 * n] = 3; xyz[3 * n + 1] = i; xyz[3 * n + 2] = 5; r[n] = 0.6; }
    off[3] = n;
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_from_paths(ctx, "paths", 3, off, xyz, r, 0, &t));
    CHECK_EQ(tt_tree_component_count(t), 1);
    /* trunk z 0..5, then: z 5..10, x 0..3 (then split: x 3..6 and y 0..4) */
    CHECK_EQ(tt_tree_segment_count(t), 5);
    CHECK_EQ(children(t, 0), 2);
    const tt_section *q = tt_tree_sections(t);
    const tt_segment *g = tt_tree_segments(t);
    CHECK_NEAR(q[g[0].first + g[0].count - 1].c[2], 5, 1e-12);
    size_t sections = 0;
    for (size_t i = 0; i < tt_tree_segment_count(t); i++)
        sections += g[i].count - 1;
    CHECK_EQ(sections, 10 + 6 + 4); /* every point once (joint copies not counted) */
    tt_tree_destroy(t);
    /* a bad path is named */
    off[1] = 1;
    CHECK_EQ(tt_tree_from_paths(ctx, "bad.vtp", 3, off, xyz, r, 0, &t), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "bad.vtp") && strstr(tt_context_message(ctx), "path 0"));
    tt_context_destroy(ctx);
    return 0;
}

TEST(tre_reads_tubes_and_parents)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tre_read(ctx, tt_test_src("tests/data/tre/example.tre"), &t));
    CHECK_EQ(tt_tree_component_count(t), 1);
    /* tube 1 split at its point 2 (z=8) and point 4's end; tube 2 at point 2;
     * tube 3 (reversed: its last point is the near end) at tube 1's end (z=16) */
    size_t pts = 0;
    const tt_segment *g = tt_tree_segments(t);
    for (size_t i = 0; i < tt_tree_segment_count(t); i++)
        pts += g[i].count - (g[i].parent >= 0 ? 1 : 0);
    CHECK_EQ(pts, 5 + 4 + 3);
    const tt_section *q = tt_tree_sections(t);
    CHECK_NEAR(q[g[0].first + g[0].count - 1].c[2], 8, 1e-12);
    CHECK_NEAR(q[0].r, 2, 1e-12);
    /* the radius column named "radius" was found */
    int found = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); i++)
        if (fabs(q[i].c[1] + 12) < 1e-12 && fabs(q[i].r - 0.8) < 1e-12)
            found = 1;
    CHECK(found);
    tt_tree_destroy(t);
    /* errors name the file and line */
    const char *bad = "ObjectType = Tube\nNDims = 3\nID = 0\nPointDim = x y z r\nNPoints = 2\nPoints =\n0 0 0 1\n0 0 x 1\n";
    CHECK_EQ(tt_tre_parse(ctx, "bad.tre", bad, strlen(bad), &t), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "bad.tre:8"));
    const char *neg = "ObjectType = Tube\nID = 0\nPointDim = x y z r\nNPoints = 2\nPoints =\n0 0 0 1\n0 0 1 -1\n";
    CHECK_EQ(tt_tre_parse(ctx, "neg.tre", neg, strlen(neg), &t), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "neg.tre:7"));
    const char *shortf = "ObjectType = Tube\nID = 0\nPointDim = x y z r\nNPoints = 3\nPoints =\n0 0 0 1\n0 0 1 1\n";
    CHECK_EQ(tt_tre_parse(ctx, "short.tre", shortf, strlen(shortf), &t), TT_ERR_PARSE);
    const char *bin = "ObjectType = Tube\nBinaryData = True\nPointDim = x y z r\nNPoints = 3\nPoints =\n";
    CHECK_EQ(tt_tre_parse(ctx, "bin.tre", bin, strlen(bin), &t), TT_ERR_UNSUPPORTED);
    CHECK_EQ(tt_tre_read(ctx, "/nonexistent/x.tre", &t), TT_ERR_IO);
    tt_context_destroy(ctx);
    return 0;
}
