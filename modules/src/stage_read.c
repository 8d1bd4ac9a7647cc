/* Stage "read": a DICOM directory or a NIfTI/NRRD/MHA file -> the job's volume. */
#include "stages.h"

static const tt_param_def params[] = {
    {"series", TT_PARAM_STRING, NULL, 0, 0, NULL,
     "SeriesInstanceUID to read from a directory holding several series (default: the CT "
     "series with the most slices)", "Series UID", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {"modality", TT_PARAM_ENUM, "auto", 0, 0, "auto|ct|mr|any",
     "what the voxel values are: auto (CT series are read; HU or other units are decided from "
     "the DICOM modality, else from the values: air near -1000 and water near 0 mean CT), ct "
     "(HU: bone blocked, an enhancement floor), mr (MR or other units: the lumen band is learnt "
     "from the data; MR series are read), any (any series; decided as auto)", "Modality", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {"irregular", TT_PARAM_ENUM, "resample", 0, 0, "resample|refuse",
     "series with uneven slice steps, gaps or gantry tilt: resample onto a regular grid "
     "with a warning, or refuse them", "Irregular series", 0, TT_PARAM_ADVANCED, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    tt_read_options opt;
    tt_read_options_default(&opt);
    const char *series = tt_params_string(p, "series");
    opt.series_uid = series && *series ? series : NULL;
    int m = tt_params_enum(p, "modality");
    opt.any_modality = m == 2 || m == 3; /* mr, any */
    opt.refuse_irregular = tt_params_enum(p, "irregular") == 1;
    tt_volume *vol = tt_job_volume(job);
    tt_volume_free(vol);
    tt_status st = tt_volume_read(ctx, tt_job_input(job), &opt, vol);
    if (st)
        return st;
    tt_job_fact(job, "voxels", (double)tt_volume_voxel_count(vol));
    if (vol->meta) {
        tt_job_fact_text(job, "series_uid", vol->meta->series_uid);
        tt_job_fact_text(job, "modality", vol->meta->modality);
        tt_job_fact(job, "slices", (double)vol->meta->source_slices);
        tt_job_fact(job, "resampled", vol->meta->resampled);
    }
    return TT_OK;
}

const tt_stage tt_stage_read = {"read", "read a CT volume (DICOM series, NIfTI, NRRD, MHA)",
                                TT_KIND_PATH, TT_KIND_VOLUME, params, run};
