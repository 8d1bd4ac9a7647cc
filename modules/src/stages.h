/* Private: the stage definitions (one stage_<name>.c each) and helpers the
 * stage wrappers share.  The registry lists them in pipeline order. */
#ifndef TT_MODULES_STAGES_H
#define TT_MODULES_STAGES_H

#include "tubetree/modules.h"

extern const tt_stage tt_stage_read;
extern const tt_stage tt_stage_extract;
extern const tt_stage tt_stage_prepare;
extern const tt_stage tt_stage_tile;
extern const tt_stage tt_stage_subdivide;
extern const tt_stage tt_stage_export;

/* Copy an option into a library options struct only when it was set: the
 * library's own default stays the default (the tables repeat it for help and
 * Slicer; a test checks that they agree). */
static inline void tt_opt_double_(const tt_params *p, const char *name, double *field)
{
    if (tt_params_is_set(p, name))
        *field = tt_params_double(p, name);
}
static inline void tt_opt_int_(const tt_params *p, const char *name, int *field)
{
    if (tt_params_is_set(p, name))
        *field = (int)tt_params_int(p, name);
}
static inline void tt_opt_bool_(const tt_params *p, const char *name, int *field)
{
    if (tt_params_is_set(p, name))
        *field = tt_params_bool(p, name);
}

/* The binary mask of the segmentation the job's tree was extracted from
 * (stage_mask.c): *mask tt_alloc'ed [voxel count], or NULL when the input
 * was an image or a centerline file. */
tt_status tt_job_segmentation_mask_(tt_context *ctx, const tt_params *p, tt_job *job,
                                    uint8_t **mask);

/* tree with every radius replaced by the mask's inscribed radius at the
 * point (tt_mask_inscribed_radius; half a voxel where the point lies
 * outside the mask, counted in *outside): VMTK's MaximumInscribedSphereRadius
 * for centerlines.vtp.  *out is NULL for an empty tree. */
tt_status tt_tree_inscribed_radii_(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                                   const tt_tree *tree, tt_tree **out, size_t *outside);

/* The stage tt_pipeline_run is running (for tt_job_fact's group); set by the
 * runner. */
void tt_job_begin_stage_(tt_job *job, const tt_stage *stage, int index, int count);

/* Replace the prefix old_dir of recorded file paths, and its first mention
 * in warnings, by new_dir (tt_run, after renaming its temporary directory). */
tt_status tt_job_rebase_files_(tt_job *job, const char *old_dir, const char *new_dir);
/* Append a stage record and move the context's warnings into the job. */
tt_status tt_job_record_(tt_job *job, const tt_stage_record *rec);
/* 1 when a fact could not be stored since the last call (stages do not check
 * each tt_job_fact; the pipeline fails the stage instead of writing a report
 * that lacks it). */
int tt_job_facts_lost_(tt_job *job);

#endif
