/* tubetree extract INPUT -o TREE.swc: read a CT study and track its vessels
 * into a centerline tree (LPS mm) — the pipeline stopped after "extract". */
#include "cli.h"
#include "commands.h"

static const cli_spec spec = {
    "extract", "INPUT -o TREE.{swc,vtp} [--seed x,y,z] [options]",
    "Reads a CT angiography study (a DICOM directory, or .nii/.nii.gz/.nrrd/.mha) and tracks\n"
    "its vessels into a centerline tree with radii, written in LPS mm.",
    "read", "extract", {cli_opt_output_file, NULL, NULL}, 1, 1, NULL,
};

int cmd_extract(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    tt_job *job = NULL;
    const char *out = tt_params_string(c.params, "output");
    tt_status st = out ? TT_OK : tt_error(c.ctx, TT_ERR_USAGE, "-o/--output TREE is required");
    if (!st)
        st = tt_job_create(c.ctx, &job);
    if (!st)
        st = tt_job_set_input(job, c.pos[0]);
    if (!st) {
        tt_job_set_progress(job, cli_progress, &c);
        st = tt_pipeline_run(c.ctx, c.params, "read", "extract", job);
    }
    if (!st) {
        const tt_volume *vol = tt_job_volume(job);
        char header[512];
        snprintf(header, sizeof header,
                 "tubetree %s centerlines of %s; space LPS; units mm; source series %s",
                 TT_VERSION_STRING, c.pos[0],
                 vol->meta && vol->meta->series_uid[0] ? vol->meta->series_uid : "(none)");
        st = cli_write_tree(c.ctx, tt_job_raw_tree(job), out, header);
    }
    if (!st && !c.quiet) {
        for (size_t i = 0; i < tt_job_warning_count(job); i++)
            fprintf(stderr, "tubetree extract: warning: %s\n", tt_job_warning(job, i));
        fprintf(stderr, "tubetree extract: wrote %s: %zu segments\n", out,
                tt_tree_segment_count(tt_job_raw_tree(job)));
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
