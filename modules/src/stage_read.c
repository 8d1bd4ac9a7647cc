/* Stage "read": a DICOM directory or a NIfTI/NRRD/MHA file -> the job's volume. */
#include "stages.h"

static const tt_param_def params[] = {
    {"series", TT_PARAM_STRING, NULL, 0, 0, NULL,
     "SeriesInstanceUID to read from a directory holding several series (default: the CT "
     "series with the most slices)", "Series UID", 0, TT_PARAM_ADVANCED},
    {"modality", TT_PARAM_ENUM, "ct", 0, 0, "ct|any",
     "accept only CT series (ct) or any modality (any)", "Modality", 0, TT_PARAM_ADVANCED},
    {"irregular", TT_PARAM_ENUM, "resample", 0, 0, "resample|refuse",
     "series with uneven slice steps, gaps or gantry tilt: resample onto a regular grid "
     "with a warning, or refuse them", "Irregular series", 0, TT_PARAM_ADVANCED},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    (void)p;
    return tt_error(ctx, TT_ERR_UNSUPPORTED, "%s: reading volumes is not in this build yet",
                    tt_job_input(job) ? tt_job_input(job) : "(no input)");
}

const tt_stage tt_stage_read = {"read", "read a CT volume (DICOM series, NIfTI, NRRD, MHA)",
                                TT_KIND_PATH, TT_KIND_VOLUME, params, run};
