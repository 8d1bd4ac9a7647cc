/* Stage "prepare": the raw tree -> the prepared tree (down-sampling, clean
 * joints, curvature); --no-prepare passes the tree through unchanged. */
#include "stages.h"

static const tt_param_def params[] = {
    {"prepare", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "prepare the centerlines before tiling (--no-prepare: tile the cross-sections exactly "
     "as given, the paper's conformance mode)", "Prepare centerlines", 0, 0},
    {"spacing-factor", TT_PARAM_DOUBLE, "1", 0.05, 20, NULL,
     "spacing of cross-sections as a factor of the local diameter", "Spacing factor", 0, 0},
    {"units", TT_PARAM_ENUM, "mm", 0, 0, "mm|cm|m",
     "units of a centerline file's coordinates and radii (converted to mm)", "Units", 0,
     TT_PARAM_NO_SLICER},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    if (!tt_params_bool(p, "prepare"))
        return TT_OK; /* tt_job_tree() falls back to the raw tree */
    (void)job;
    return tt_error(ctx, TT_ERR_UNSUPPORTED,
                    "prepare: centerline preparation is not in this build yet (use --no-prepare)");
}

const tt_stage tt_stage_prepare = {"prepare", "down-sample the centerlines and clean the joints",
                                   TT_KIND_TREE, TT_KIND_TREE, params, run};
