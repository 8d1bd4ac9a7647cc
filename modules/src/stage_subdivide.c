/* Stage "subdivide": the base mesh -> the smooth surface (Catmull–Clark). */
#include "stages.h"

static const tt_param_def params[] = {
    {"level", TT_PARAM_INT, "2", 0, 10, NULL,
     "Catmull-Clark subdivision level (0: the base mesh; each level has 4 times the quads)",
     "Subdivision level", 0, 0},
    {"limit", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "project the final level onto the limit surface", "Limit surface", 0, TT_PARAM_ADVANCED},
    {"fit", TT_PARAM_ENUM, "ideal", 0, 0, "ideal|none",
     "fit the surface to the measured radii (ideal) or keep plain Catmull-Clark (none)",
     "Radius fit", 0, TT_PARAM_ADVANCED},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    if (tt_params_int(p, "level") == 0)
        return TT_OK; /* the final mesh is the base mesh */
    (void)job;
    return tt_error(ctx, TT_ERR_UNSUPPORTED,
                    "subdivide: subdivision is not in this build yet (use --level 0)");
}

const tt_stage tt_stage_subdivide = {"subdivide", "subdivide the base mesh into a smooth surface",
                                     TT_KIND_MESH, TT_KIND_MESH, params, run};
