/* Stage "extract": the job's volume -> the raw centerline tree (vessel tracking). */
#include "stages.h"

static const tt_param_def params[] = {
    {"seed", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "a point inside the vessel to start from, x,y,z in LPS mm (default: the largest bright "
     "tubular structure)", "Seed point", 0, 0},
    {"radius-min", TT_PARAM_DOUBLE, "0.5", 0.05, 100, NULL,
     "smallest vessel radius searched, mm", "Minimum radius (mm)", 0, 0},
    {"radius-max", TT_PARAM_DOUBLE, "16", 0.1, 200, NULL,
     "largest vessel radius searched, mm", "Maximum radius (mm)", 0, 0},
    {"lumen-low", TT_PARAM_DOUBLE, NULL, -2000, 5000, NULL,
     "lower HU bound of the lumen (default: automatic)", "Lumen low (HU)", 0, TT_PARAM_ADVANCED},
    {"lumen-high", TT_PARAM_DOUBLE, NULL, -2000, 5000, NULL,
     "upper HU bound of the lumen; brighter voxels are bone (default: automatic)",
     "Lumen high (HU)", 0, TT_PARAM_ADVANCED},
    {"vesselness", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "use the Hessian vesselness for the automatic seed and the leak guard", "Vesselness", 0,
     TT_PARAM_ADVANCED},
    {"roi-min", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "corner of a box to work in, x,y,z LPS mm (with --roi-max)", "ROI corner 1", 0,
     TT_PARAM_ADVANCED},
    {"roi-max", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "opposite corner of the box to work in, x,y,z LPS mm", "ROI corner 2", 0, TT_PARAM_ADVANCED},
    {"spur-factor", TT_PARAM_DOUBLE, "1.5", 0, 20, NULL,
     "a leaf branch shorter than this times the radius at its junction is pruned",
     "Spur factor", 0, TT_PARAM_ADVANCED},
    {"min-branch", TT_PARAM_DOUBLE, "0", 0, 1000, NULL,
     "leaf branches shorter than this (mm) are pruned (0: 1.5 voxels)", "Minimum branch (mm)", 0,
     TT_PARAM_ADVANCED},
    {"max-trees", TT_PARAM_INT, "1", 1, 1000, NULL, "keep this many largest trees",
     "Trees kept", 0, TT_PARAM_ADVANCED},
    {"threads", TT_PARAM_INT, "0", 0, 256, NULL, "threads for the image filters (0: 2)",
     "Threads", 0, TT_PARAM_ADVANCED},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    (void)p;
    (void)job;
    return tt_error(ctx, TT_ERR_UNSUPPORTED, "extract: vessel tracking is not in this build yet");
}

const tt_stage tt_stage_extract = {"extract", "track the vessels into a centerline tree with radii",
                                   TT_KIND_VOLUME, TT_KIND_TREE, params, run};
