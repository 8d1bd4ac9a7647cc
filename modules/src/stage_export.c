/* Stage "export": checks the final mesh and writes the outputs the job asks
 * for: one mesh file (tt_job_output) and/or the standard set in a directory
 * (tt_job_outdir). */
#include "stages.h"

static const tt_param_def params[] = {
    {"space", TT_PARAM_ENUM, "LPS", 0, 0, "LPS|RAS",
     "coordinate space of the mesh files: LPS (DICOM, ITK) or RAS (3D Slicer's world)",
     "Space", 0, TT_PARAM_NO_SLICER},
    {"triangles", TT_PARAM_BOOL, "false", 0, 0, NULL, "write triangles instead of quads",
     "Triangles", 0, TT_PARAM_NO_SLICER},
    {"ascii", TT_PARAM_BOOL, "false", 0, 0, NULL, "write PLY (and VTK) files as text",
     "ASCII", 0, TT_PARAM_NO_SLICER},
    {"self-intersections", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "check the surface for self-intersections (in the report)", "Check self-intersections", 0,
     TT_PARAM_ADVANCED},
    {"preview", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write preview.png: the surface over a maximum-intensity projection", "Preview", 0,
     TT_PARAM_NO_SLICER},
    {"seg", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write surface-seg.dcm: a DICOM Surface Segmentation of the surface", "DICOM surface", 0,
     TT_PARAM_NO_SLICER},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    (void)p;
    (void)job;
    return tt_error(ctx, TT_ERR_UNSUPPORTED, "export: mesh export is not in this build yet");
}

const tt_stage tt_stage_export = {"export", "check the surface and write the output files",
                                  TT_KIND_MESH, TT_KIND_PATH, params, run};
