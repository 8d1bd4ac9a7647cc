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
    tt_job *job;
    const char *out = tt_params_string(c.params, "output");
    tt_status st = cli_run_stages(&c, "TREE", 0, "read", "extract", &job);
    if (!st) {
        const tt_volume *vol = tt_job_volume(job);
        char header[512];
        snprintf(header, sizeof header,
                 "tubetree %s centerlines of %s; space LPS; units mm; source series %s",
                 TT_VERSION_STRING, c.pos[0],
                 vol->meta && vol->meta->series_uid[0] ? vol->meta->series_uid : "(none)");
        st = cli_write_tree(c.ctx, tt_job_raw_tree(job), out, header);
    }
    cli_print_warnings(&c, job); /* also when it failed: they may say why */
    if (!st && !c.quiet) {
        fprintf(stderr, "tubetree extract: wrote %s: %zu segments\n", out,
                tt_tree_segment_count(tt_job_raw_tree(job)));
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
