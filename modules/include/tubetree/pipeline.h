/*
 * tubetree pipeline — embedding the whole pipeline: a CT study (or a
 * centerline file) in, a directory of results out.
 *
 *     tt_context *ctx = tt_context_create(NULL);
 *     tt_params *p;  tt_params_create(ctx, &p);
 *     tt_params_add_stages(ctx, p, NULL, NULL);      // every stage's options
 *     tt_params_set(ctx, p, "seed", "12.5,-40,103"); // the same text the CLI takes
 *     tt_params_set(ctx, p, "level", "2");
 *     tt_job *job;   tt_job_create(ctx, &job);
 *     tt_job_set_progress(job, my_progress, my_window); // nonzero return cancels
 *     tt_status st = tt_run(ctx, p, "/data/cta/dicom", "/data/cta/tubetree", 0, job);
 *     if (st) show(tt_context_message(ctx));          // names the file and the problem
 *     ... tt_job_final_mesh(job), tt_job_file(job, i) ...
 *     tt_job_destroy(job); tt_params_destroy(p); tt_context_destroy(ctx);
 *
 * The stages, parameters and jobs are declared in stages.h (included by
 * modules.h); this header adds the directory run and the report.  One
 * context and one job per thread; tt_job_cancel() may be called from any
 * thread.
 */
#ifndef TUBETREE_PIPELINE_H
#define TUBETREE_PIPELINE_H

#include "tubetree/modules.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The files tt_run writes into its output directory (those that apply). */
#define TT_OUT_SURFACE_VTP "surface.vtp"          /* VTK XML, normals, SPACE field data */
#define TT_OUT_SURFACE_STL "surface.stl"          /* binary STL, "SPACE=..." header      */
#define TT_OUT_CENTERLINES_VTP "centerlines.vtp"  /* VMTK-style polylines with radii    */
#define TT_OUT_CENTERLINES_SWC "centerlines.swc"  /* the tree the surface is fitted to  */
#define TT_OUT_PREPARED_SWC "centerlines-prepared.swc" /* the prepared (tiled) tree     */
#define TT_OUT_CENTERLINES_MRK "centerlines.mrk.json" /* 3D Slicer markups curves      */
#define TT_OUT_SEGMENTATION "surface-seg.dcm"     /* DICOM Surface Segmentation         */
#define TT_OUT_LABELMAP "labelmap.nii.gz"        /* the surface voxelised on the CT grid */
#define TT_OUT_LABELMAP_SEG "labelmap-seg.dcm"    /* the same as a DICOM Segmentation   */
#define TT_OUT_REPORT "report.json"               /* see tt_write_report                */
#define TT_OUT_PREVIEW "preview.png"              /* surface over a MIP of the volume   */

/* Run the pipeline on `input` (DICOM directory, volume file, or centerline
 * file: then it starts at "prepare") and write the results into `outdir`.
 * The directory is built as "<outdir>.tmp-XXXXXX" beside it and renamed
 * onto outdir at the end, so a failed or cancelled run leaves nothing
 * behind.  An existing outdir is TT_ERR_EXISTS unless `force` (then it is
 * replaced only after the new one is complete).  params may hold any subset
 * of the stage options (missing ones take their defaults).  The job keeps
 * the data, timings and facts for the caller; tt_job_file() lists the final
 * paths.  The input is never modified. */
tt_status tt_run(tt_context *ctx, const tt_params *params, const char *input,
                 const char *outdir, int force, tt_job *job);

/* Rename the finished directory `tmp` (made beside `dir`, e.g. by mkdtemp as
 * "<dir>.tmp-<pid>-XXXXXX") onto `dir`, giving it the usual mode (0777 less
 * the umask).  An existing dir (the caller decided that it may go) is first
 * moved aside as "<dir>.old-<pid>-XXXXXX", put back if the rename fails and
 * removed after it succeeds.  On failure tmp is left for the caller to
 * remove; the message names dir. */
tt_status tt_replace_dir(tt_context *ctx, const char *tmp, const char *dir);

/* Write report.json for a job (atomically): tubetree version, input (path,
 * kind, series UID, size, spacing, origin, orientation), parameters with
 * their values, per-stage seconds / CPU seconds / peak and current memory,
 * tree and mesh counts, the mesh checks, facts per stage, warnings and files. */
tt_status tt_write_report(tt_context *ctx, const tt_job *job, const tt_params *params,
                          const char *path);

/* The same report as a JSON text (tt_alloc'ed, NUL-terminated; tt_free it). */
tt_status tt_report_json(tt_context *ctx, const tt_job *job, const tt_params *params,
                         char **json);

/* The 3D Slicer CLI module: its own inputs and outputs (the volume by index,
 * the models and files it writes; group "io"), the defaults in which it
 * differs from the stage tables (name, value pairs, NULL-terminated), and the
 * whole parameter set the module takes (io + every stage + those defaults). */
extern const tt_param_def tt_slicer_params[];
extern const char *const tt_slicer_defaults[];
tt_status tt_slicer_params_create(tt_context *ctx, tt_params **out);

/* The SlicerExecutionModel XML description of `tubetree` as a 3D Slicer CLI
 * module, generated from tt_slicer_params_create's set (tt_alloc'ed; tt_free).
 * _params: from a given set (its TT_PARAM_NO_SLICER parameters left out). */
tt_status tt_slicer_xml(tt_context *ctx, char **xml);
tt_status tt_slicer_xml_params(tt_context *ctx, const tt_params *params, char **xml);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_PIPELINE_H */
