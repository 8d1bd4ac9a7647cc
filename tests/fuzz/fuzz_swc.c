/* SWC text -> tree; a tree that parses writes and reads back with no more
 * sections than it had (the writer merges joint copies). */
#include "fuzz_util.h"
#include "tubetree/mesher.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 100000);
    tt_tree *t = NULL;
    tt_status st = tt_swc_parse(ctx, "fuzz.swc", (const char *)data, size, &t);
    if (st == TT_OK) {
        FUZZ_ASSERT(t != NULL, "TT_OK without a tree");
        const char *path = fuzz_write("out.swc", NULL, 0, 0);
        tt_tree *u = NULL;
        st = tt_swc_write(ctx, t, path, "fuzz");
        FUZZ_ASSERT(st == TT_OK, "write: %s", tt_context_message(ctx));
        st = tt_swc_read(ctx, path, &u);
        FUZZ_ASSERT(st == TT_OK, "read back: %s", tt_context_message(ctx));
        FUZZ_ASSERT(tt_tree_section_count(u) <= tt_tree_section_count(t), "read back grew");
        tt_tree_destroy(u);
        tt_tree_destroy(t);
    } else {
        FUZZ_ASSERT(t == NULL, "error %d left a tree", (int)st);
        FUZZ_ASSERT(tt_context_message(ctx)[0], "error %d without a message", (int)st);
    }
    tt_context_destroy(ctx);
    return 0;
}
