/* Stage "tile": the prepared tree -> the quad base mesh (the paper, §2.3). */
#include "stages.h"

static const tt_param_def params[] = {
    {"caps", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "close the root and every leaf with one quad (a closed surface)", "Close ends", 0, 0},
    {"straightest", TT_PARAM_ENUM, "direction", 0, 0, "direction|diameter|subtree",
     "which forward child continues a joint's segment: the most aligned (the paper), the "
     "widest, or the one with the largest sub-tree", "Straightest child", 0, TT_PARAM_ADVANCED},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    (void)p;
    (void)job;
    return tt_error(ctx, TT_ERR_UNSUPPORTED, "tile: the tiler is not in this build yet");
}

const tt_stage tt_stage_tile = {"tile", "tile the tree into a quad base mesh", TT_KIND_TREE,
                                TT_KIND_MESH, params, run};
