/* Arbitrary bytes -> a tree -> tt_prepare -> tt_tile -> tt_mesh_check.
 * The guarantee checked: whatever the tree, preparing and tiling either
 * fails with a message or gives an oriented 2-manifold (closed when capped).
 * The raw tree is tiled too (it must not crash; geometry may be degenerate).
 *
 * Byte 0: bit 0 points mode (tt_tree_from_points: any parents, cycles),
 *         bit 1 caps, bits 2-3 straightest rule.
 * Segment mode, records: [parent selector][n] then n x [dx dy dz r]:
 *   selector 255 or the first record: a new root (gets one extra section at
 *   its parent position), else parent = selector % segments so far;
 *   n = 1 + (byte % 6) sections, steps (int8)/8 mm, r = 0.05 + byte/16 mm.
 * Points mode, records: [parent][x y z r]: parent 255 = -1, else index
 *   parent % points (any, including itself); x y z as int8/4 mm. */
#include "fuzz_util.h"
#include "tubetree/mesher.h"

#define MAX_SEGMENTS 300
#define MAX_POINTS 600

static tt_tree *segments_tree(tt_context *ctx, const uint8_t *d, size_t n)
{
    tt_tree *t = NULL;
    if (tt_tree_create(ctx, &t))
        return NULL;
    size_t i = 0, nseg = 0;
    while (i + 2 <= n && nseg < MAX_SEGMENTS) {
        int root = nseg == 0 || d[i] == 255;
        int32_t parent = root ? -1 : (int32_t)(d[i] % nseg);
        size_t k = 1 + d[i + 1] % 6;
        i += 2;
        if (i + 4 * k > n)
            break;
        tt_section s[8];
        double p[3] = {0, 0, 0};
        if (parent >= 0) {
            const tt_segment *g = tt_tree_segments(t) + parent;
            const tt_section *last = tt_tree_sections(t) + g->first + g->count - 1;
            memcpy(p, last->c, sizeof p);
        } else {
            p[0] = (double)nseg * 40.0;
        }
        size_t m = 0;
        if (root) {
            memcpy(s[0].c, p, sizeof p);
            s[0].r = 0.05 + d[i + 3] / 16.0;
            m = 1;
        }
        for (size_t j = 0; j < k; j++, i += 4) {
            for (int x = 0; x < 3; x++)
                p[x] += (int8_t)d[i + x] / 8.0;
            memcpy(s[m].c, p, sizeof p);
            s[m].r = 0.05 + d[i + 3] / 16.0;
            m++;
        }
        if (tt_tree_add_segment(ctx, t, parent, m, s, NULL) == TT_OK)
            nseg++;
    }
    return t;
}

static tt_tree *points_tree(tt_context *ctx, const uint8_t *d, size_t n)
{
    size_t np = n / 5 < MAX_POINTS ? n / 5 : MAX_POINTS;
    if (!np)
        return NULL;
    double xyz[3 * MAX_POINTS], r[MAX_POINTS];
    int64_t parent[MAX_POINTS];
    for (size_t i = 0; i < np; i++) {
        const uint8_t *q = d + 5 * i;
        parent[i] = q[0] == 255 ? -1 : (int64_t)(q[0] % np);
        for (int x = 0; x < 3; x++)
            xyz[3 * i + x] = (int8_t)q[1 + x] / 4.0;
        r[i] = 0.05 + q[4] / 16.0;
    }
    tt_tree *t = NULL;
    tt_status st = tt_tree_from_points(ctx, np, xyz, r, parent, NULL, &t);
    FUZZ_ASSERT((st == TT_OK) == (t != NULL), "from_points status %d", (int)st);
    return t;
}

static void tile_and_check(tt_context *ctx, const tt_tree *t, const tt_tile_options *to,
                           int must_be_manifold, const char *what)
{
    tt_mesh m;
    tt_mesh_init(&m);
    tt_status st = tt_tile(ctx, t, to, &m, NULL);
    if (st == TT_OK) {
        size_t bp = 0, bf = 0;
        FUZZ_ASSERT(tt_tile_bound(ctx, t, to, &bp, &bf) == TT_OK, "bound");
        FUZZ_ASSERT(bp == m.point_count && bf == m.face_count,
                    "%s: tt_tile_bound %zu/%zu but tiled %zu/%zu", what, bp, bf, m.point_count,
                    m.face_count);
        for (size_t i = 0; i < m.face_count * m.face_size; i++)
            FUZZ_ASSERT(m.faces[i] < m.point_count, "%s: index out of range", what);
        tt_mesh_report rep;
        FUZZ_ASSERT(tt_mesh_check(ctx, &m, NULL, &rep) == TT_OK, "check: %s",
                    tt_context_message(ctx));
        if (must_be_manifold) {
            FUZZ_ASSERT(rep.oriented,
                        "%s: not an oriented manifold: %zu nonmanifold edges, %zu vertices, "
                        "%zu misoriented, %zu degenerate faces",
                        what, rep.nonmanifold_edges, rep.nonmanifold_vertices,
                        rep.misoriented_edges, rep.degenerate_faces);
            FUZZ_ASSERT(!to->caps || rep.closed, "%s: capped but %zu boundary edges", what,
                        rep.boundary_edges);
        }
    } else {
        FUZZ_ASSERT(!must_be_manifold || st == TT_ERR_LIMIT || st == TT_ERR_NOMEM,
                    "%s: tiling a prepared tree failed: %s", what, tt_context_message(ctx));
        FUZZ_ASSERT(m.point_count == 0 && m.face_count == 0, "%s: failed tile left a mesh", what);
    }
    tt_mesh_free(&m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 200000);
    tt_context_set_limit(ctx, TT_LIMIT_MESH_FACES, 200000);
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.caps = (data[0] >> 1) & 1;
    to.straightest = (tt_straightest)(((data[0] >> 2) & 3) % 3);
    tt_tree *t = (data[0] & 1) ? points_tree(ctx, data + 1, size - 1)
                               : segments_tree(ctx, data + 1, size - 1);
    if (t && tt_tree_segment_count(t) > 0) {
        tile_and_check(ctx, t, &to, 0, "raw tree");
        tt_tree *p = NULL;
        tt_prepare_stats ps;
        tt_status st = tt_prepare(ctx, t, NULL, &p, &ps);
        if (st == TT_OK) {
            FUZZ_ASSERT(p != NULL, "prepare OK without a tree");
            if (tt_tree_segment_count(p) > 0)
                tile_and_check(ctx, p, &to, 1, "prepared tree");
        } else {
            FUZZ_ASSERT(p == NULL, "prepare failed but left a tree");
            FUZZ_ASSERT(st == TT_ERR_LIMIT || st == TT_ERR_NOMEM || st == TT_ERR_INVALID,
                        "prepare of a valid tree: %s", tt_context_message(ctx));
        }
        tt_tree_destroy(p);
    }
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
