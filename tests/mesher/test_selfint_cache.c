/* The incremental self-intersection test (selfint_cache.c) against the
 * whole-mesh test on meshes that change between calls. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint_cache.h"

#include <stdlib.h>
#include <string.h>

/* cache and whole-mesh pairs of m agree (count and list); 0 when they do */
static int agree(tt_context *ctx, tt_selfint_cache **cache, const tt_mesh *m, size_t *pairs_out)
{
    size_t n1 = 0, n2 = 0, cap = 1 << 16;
    uint32_t *p1 = malloc(2 * cap * sizeof *p1), *p2 = malloc(2 * cap * sizeof *p2);
    int bad = !p1 || !p2 || tt_mesh_self_intersection_pairs_(ctx, m, &n1, p1, cap) ||
              tt_selfint_cache_pairs(ctx, cache, m, -1, &n2, p2, cap) || n1 != n2 ||
              n1 > cap || memcmp(p1, p2, 2 * n1 * sizeof *p1);
    *pairs_out = n1;
    free(p1);
    free(p2);
    return bad;
}

/* m with its points in reverse order and its faces in reverse order (the
 * same surface, every index different) */
static int reversed(tt_context *ctx, const tt_mesh *m, tt_mesh *r)
{
    tt_mesh_init(r);
    if (tt_mesh_reserve(ctx, r, m->point_count, m->face_count, m->face_size, 0, 1))
        return 1;
    size_t np = m->point_count, nf = m->face_count, fs = m->face_size;
    for (size_t i = 0; i < np; i++)
        memcpy(r->points + 3 * (np - 1 - i), m->points + 3 * i, 3 * sizeof(double));
    for (size_t f = 0; f < nf; f++) {
        for (size_t k = 0; k < fs; k++)
            r->faces[fs * (nf - 1 - f) + k] = (uint32_t)(np - 1 - m->faces[fs * f + k]);
        r->face_segment[nf - 1 - f] = m->face_segment[f];
    }
    r->point_count = np;
    r->face_count = nf;
    return 0;
}

TEST(selfint_cache_matches_whole_mesh)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = 3;
    ro.target_slabs = 400;
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_random(ctx, &ro, &t));
    tt_tile_options to;
    tt_tile_options_default(&to);
    tt_mesh m, r;
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_tile(ctx, t, &to, &m, NULL));
    tt_selfint_cache *cache = NULL;
    size_t n0, n1, n2, n3;
    CHECK(!agree(ctx, &cache, &m, &n0)); /* first call: everything tested */
    CHECK_EQ(tt_selfint_cache_known(cache), 0);
    CHECK(n0 > 0); /* an unprepared random tree folds at its joints */
    CHECK(!agree(ctx, &cache, &m, &n1)); /* the same mesh: everything known */
    CHECK_EQ(tt_selfint_cache_known(cache), m.face_count);
    CHECK_EQ(n1, n0);
    /* one segment's points pushed sideways: its faces are tested again,
     * against known and new faces (pairs appear and go) */
    int32_t seg = m.face_segment[m.face_count / 2];
    char *moved = calloc(m.point_count, 1);
    CHECK(moved != NULL);
    for (size_t f = 0; f < m.face_count; f++)
        if (m.face_segment[f] == seg)
            for (unsigned k = 0; k < 4; k++)
                moved[m.faces[4 * f + k]] = 1;
    for (size_t i = 0; i < m.point_count; i++)
        if (moved[i])
            m.points[3 * i] += 1.5, m.points[3 * i + 1] += 0.7;
    free(moved);
    CHECK(!agree(ctx, &cache, &m, &n2));
    size_t known = tt_selfint_cache_known(cache);
    CHECK(known > 0 && known < m.face_count);
    /* the same surface with every index changed: still the whole-mesh pairs */
    CHECK(!reversed(ctx, &m, &r));
    CHECK(!agree(ctx, &cache, &r, &n3));
    CHECK_EQ(tt_selfint_cache_known(cache), r.face_count);
    CHECK_EQ(n3, n2);
    /* two points made equal: both lose their identity, their faces are tested */
    memcpy(r.points, r.points + 3, 3 * sizeof(double));
    CHECK(!agree(ctx, &cache, &r, &n3));
    CHECK(tt_selfint_cache_known(cache) < r.face_count);
    tt_selfint_cache_destroy(ctx, cache);
    tt_mesh_free(&m);
    tt_mesh_free(&r);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
