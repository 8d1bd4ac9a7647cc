/* tubetree prepare TREE -o OUT.swc: the preparation stage alone, so other
 * tools can use the cleaned centerlines. */
#include "cli.h"
#include "commands.h"

static const cli_spec spec = {
    "prepare", "TREE.{swc,vtp,tre} -o OUT.{swc,vtp} [options]",
    "Prepares centerlines for tiling: down-sampling to about spacing-factor x the local\n"
    "diameter, clean joints, bends, repaired degenerate input (counted in the warnings).",
    "prepare", "prepare", {cli_opt_output_file, NULL, NULL}, 1, 1, NULL,
};

int cmd_prepare(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    tt_job *job;
    const char *out = tt_params_string(c.params, "output");
    tt_status st = cli_run_stages(&c, "OUT", 0, "prepare", "prepare", &job);
    if (!st) {
        char header[512];
        snprintf(header, sizeof header, "tubetree %s prepared centerlines of %s; space LPS; units mm",
                 TT_VERSION_STRING, c.pos[0]);
        st = cli_write_tree(c.ctx, tt_job_tree(job), out, header);
    }
    cli_print_warnings(&c, job); /* also when it failed: they may say why */
    if (!st && !c.quiet) {
        fprintf(stderr, "tubetree prepare: wrote %s: %zu segments, %zu cross-sections\n", out,
                tt_tree_segment_count(tt_job_tree(job)), tt_tree_section_count(tt_job_tree(job)));
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
