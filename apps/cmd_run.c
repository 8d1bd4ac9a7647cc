/* tubetree run INPUT -o OUTDIR: the whole pipeline, CT study in, a directory
 * of surface, centerlines, DICOM surface segmentation, report and preview out. */
#include "cli.h"
#include "commands.h"

static const char *const defaults[] = {"caps", "true", NULL};

static const cli_spec spec = {
    "run", "INPUT -o OUTDIR [--seed x,y,z] [--level N] [options]",
    "Runs the whole pipeline on INPUT (a DICOM directory, a .nii/.nii.gz/.nrrd/.mha volume,\n"
    "or a centerline file .swc/.vtp/.tre, which starts at \"prepare\") and writes into OUTDIR:\n"
    "surface.vtp, surface.stl, centerlines.swc, centerlines.vtp, surface-seg.dcm, report.json,\n"
    "preview.png.  OUTDIR is built under a temporary name and renamed at the end; an existing\n"
    "OUTDIR is replaced only with --force.",
    "read", "export", {cli_opt_output_dir, NULL, NULL}, 1, 1, defaults,
};

int cmd_run(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    tt_job *job = NULL;
    const char *out = tt_params_string(c.params, "output");
    tt_status st = out ? TT_OK : tt_error(c.ctx, TT_ERR_USAGE, "-o/--output OUTDIR is required");
    if (!st)
        st = tt_job_create(c.ctx, &job);
    double t0 = cli_now();
    if (!st) {
        tt_job_set_progress(job, cli_progress, &c);
        st = tt_run(c.ctx, c.params, c.pos[0], out, tt_params_bool(c.params, "force"), job);
    }
    cli_print_warnings(&c, job); /* also when it failed: they may say why */
    if (!st)
        cli_summary(stdout, job, out, cli_now() - t0);
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
