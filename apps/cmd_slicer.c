/* 3D Slicer: `tubetree --xml` prints the SlicerExecutionModel description
 * (generated from the library's Slicer parameter set, tt_slicer_params_create:
 * the same table and defaults this command parses); Slicer then runs
 *   tubetree [--seed x,y,z] [--level N ...] --surface S.vtp --centerlines C.vtp
 *            [--centerline_curves C.mrk.json] [--report R.json] INPUT_VOLUME
 * and reads progress from <filter-progress> lines on stdout. */
#include "cli.h"
#include "commands.h"

#include <string.h>

static const cli_spec spec = {
    "(slicer)", "--surface OUT.vtp [--centerlines C.vtp] [--report R.json] [options] VOLUME",
    "The 3D Slicer CLI module entry point (Slicer calls it; see `tubetree --xml`).",
    "read", "export", {tt_slicer_params, NULL, NULL}, 1, 1, tt_slicer_defaults,
};

int cmd_xml(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    tt_context *ctx = tt_context_create(NULL);
    char *xml = NULL;
    tt_status st = ctx ? tt_slicer_xml(ctx, &xml) : TT_ERR_NOMEM;
    if (!st)
        fputs(xml, stdout);
    else
        fprintf(stderr, "tubetree --xml: %s\n", ctx ? tt_context_message(ctx) : "out of memory");
    if (ctx)
        tt_free(ctx, xml);
    tt_context_destroy(ctx);
    return (int)st;
}

int cmd_slicer(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    c.slicer = 1;
    c.quiet = 1; /* Slicer shows stdout/stderr; the progress goes in its tags */
    printf("<filter-start>\n<filter-name>tubetree</filter-name>\n"
           "<filter-comment>CT angiography to vessel surface</filter-comment>\n</filter-start>\n");
    fflush(stdout);
    double t0 = cli_now();
    tt_job *job = NULL;
    const char *surface = tt_params_string(c.params, "surface");
    tt_status st = surface ? TT_OK : tt_error(c.ctx, TT_ERR_USAGE, "--surface OUT is required");
    if (!st)
        st = tt_job_create(c.ctx, &job);
    if (!st)
        st = tt_job_set_input(job, c.pos[0]);
    if (!st)
        st = tt_job_set_output(job, surface);
    if (!st) {
        tt_job_set_progress(job, cli_progress, &c);
        st = tt_pipeline_run(c.ctx, c.params, NULL, "export", job);
    }
    const char *cl = tt_params_string(c.params, "centerlines");
    if (!st && cl)
        st = cli_write_tree(c.ctx, tt_job_tree(job), cl, "tubetree centerlines; space LPS; units mm");
    const char *curves = tt_params_string(c.params, "centerline-curves");
    if (!st && curves)
        st = tt_markups_write_curves(c.ctx, tt_job_tree(job), curves, "LPS");
    const char *report = tt_params_string(c.params, "report");
    if (!st && report)
        st = tt_write_report(c.ctx, job, c.params, report);
    printf("<filter-end>\n<filter-name>tubetree</filter-name>\n<filter-time>%.2f</filter-time>\n"
           "</filter-end>\n",
           cli_now() - t0);
    fflush(stdout);
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
