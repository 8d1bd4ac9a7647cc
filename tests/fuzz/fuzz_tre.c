/* TubeTK .tre text -> tree. */
#include "fuzz_util.h"
#include "tubetree/mesher.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 100000);
    tt_tree *t = NULL;
    tt_status st = tt_tre_parse(ctx, "fuzz.tre", (const char *)data, size, &t);
    if (st == TT_OK) {
        FUZZ_ASSERT(t != NULL, "TT_OK without a tree");
        const tt_segment *g = tt_tree_segments(t);
        for (size_t i = 0; i < tt_tree_segment_count(t); i++)
            FUZZ_ASSERT(g[i].count >= 2 && g[i].parent < (int32_t)i, "segment %zu", i);
    } else {
        FUZZ_ASSERT(t == NULL, "error %d left a tree", (int)st);
        FUZZ_ASSERT(tt_context_message(ctx)[0], "error %d without a message", (int)st);
    }
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
