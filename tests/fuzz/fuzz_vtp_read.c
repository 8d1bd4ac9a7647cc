/* A VMTK centerline .vtp file (VTK XML PolyData) -> tt_vmtk_read: the VTK
 * reader adapter and tt_tree_from_paths behind it. */
#include "fuzz_util.h"
#include "tubetree/modules.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *in = fuzz_write("in.vtp", data, size, 0);
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 100000);
    tt_tree *t = NULL;
    tt_status st = tt_vmtk_read(ctx, in, NULL, 0, &t);
    if (st == TT_OK)
        FUZZ_ASSERT(t != NULL, "TT_OK without a tree");
    else
        FUZZ_ASSERT(t == NULL && tt_context_message(ctx)[0], "error %d", (int)st);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
