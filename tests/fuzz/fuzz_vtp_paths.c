/* VMTK-style centerline paths (decoded arrays) -> tt_tree_from_paths.
 * Byte 0: number of paths 1..8, byte 1: tolerance (byte/64, 0 = default);
 * then per path [npoints 0..40] and npoints x [x y z r] with x y z as int8/4
 * mm and r = byte/16 mm (0 is invalid and must be refused).  Identical
 * bytes give identical points, so paths can share their common part. */
#include "fuzz_util.h"
#include "tubetree/mesher.h"

#define MAX_PATHS 8
#define MAX_POINTS (MAX_PATHS * 41)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    size_t npaths = 1 + data[0] % MAX_PATHS, off[MAX_PATHS + 1] = {0}, np = 0, i = 2;
    double tol = data[1] / 64.0, xyz[3 * MAX_POINTS], r[MAX_POINTS];
    for (size_t k = 0; k < npaths; k++) {
        size_t m = i < size ? data[i++] % 41 : 0;
        for (size_t j = 0; j < m && i + 4 <= size; j++, i += 4, np++) {
            for (int x = 0; x < 3; x++)
                xyz[3 * np + x] = (int8_t)data[i + x] / 4.0;
            r[np] = data[i + 3] / 16.0;
        }
        off[k + 1] = np;
    }
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 100000);
    tt_tree *t = NULL;
    tt_status st = tt_tree_from_paths(ctx, "fuzz.vtp", npaths, off, xyz, r, tol, &t);
    if (st == TT_OK) {
        FUZZ_ASSERT(t != NULL, "TT_OK without a tree");
        const tt_segment *g = tt_tree_segments(t);
        const tt_section *s = tt_tree_sections(t);
        for (size_t k = 0; k < tt_tree_segment_count(t); k++) {
            FUZZ_ASSERT(g[k].count >= 2, "segment %zu has %u sections", k, g[k].count);
            FUZZ_ASSERT(g[k].first + g[k].count <= tt_tree_section_count(t), "segment %zu", k);
            for (uint32_t j = 0; j < g[k].count; j++)
                FUZZ_ASSERT(s[g[k].first + j].r > 0, "radius");
        }
        FUZZ_ASSERT(tt_tree_section_count(t) <= 2 * np + 2 * npaths, "%zu sections from %zu points",
                    tt_tree_section_count(t), np);
    } else {
        FUZZ_ASSERT(t == NULL, "error %d left a tree", (int)st);
        FUZZ_ASSERT(tt_context_message(ctx)[0], "error %d without a message", (int)st);
    }
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
