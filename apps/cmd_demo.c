/* tubetree demo [-o DIR]: the README's main job on the embedded default.
 * Writes the input into DIR/input, runs the whole pipeline into DIR/result
 * and prints where the outputs are with a short summary. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"
#include "commands.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>

static const char *const defaults[] = {"output", "tubetree-demo", "caps", "true", NULL};

static const cli_spec spec = {
    "demo", "[-o DIR] [--force] [options]",
    "The main job on the embedded default input: writes it into DIR/input, runs the whole\n"
    "pipeline into DIR/result (surface, centerlines, DICOM surface segmentation, report,\n"
    "preview) and prints where the outputs are.  An existing DIR needs --force.",
    "read", "export", {cli_opt_output_dir, NULL, NULL}, 0, 0, defaults,
};

/* mkdir -p; TT_ERR_IO naming the directory. */
static tt_status make_dirs(tt_context *ctx, const char *dir)
{
    char p[4096];
    if (strlen(dir) >= sizeof p)
        return tt_error(ctx, TT_ERR_IO, "%s: path too long", dir);
    strcpy(p, dir);
    for (char *s = p + 1;; s++) {
        if (*s == '/' || *s == 0) {
            char keep = *s;
            *s = 0;
            if (mkdir(p, 0777) != 0 && errno != EEXIST)
                return tt_error(ctx, TT_ERR_IO, "%s: cannot create: %s", p, strerror(errno));
            *s = keep;
            if (!keep)
                break;
        }
    }
    return TT_OK;
}

/* The embedded default input, written into dir; *input receives its path. */
static tt_status write_input(tt_context *ctx, const char *dir, char *input, size_t size)
{
    tt_tree *tree = NULL;
    tt_status st = cli_join(ctx, input, size, dir, "example.swc");
    if (!st)
        st = tt_tree_example(ctx, &tree);
    if (!st)
        st = tt_swc_write(ctx, tree, input,
                          "tubetree example tree (liver-portal-like); space LPS; units mm");
    tt_tree_destroy(tree);
    return st;
}

int cmd_demo(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    const char *dir = tt_params_string(c.params, "output");
    int force = tt_params_bool(c.params, "force");
    char indir[4096], input[4096], result[4096];
    struct stat sb;
    tt_job *job = NULL;
    double t0 = cli_now();
    tt_status st = cli_join(c.ctx, indir, sizeof indir, dir, "input");
    if (!st)
        st = cli_join(c.ctx, result, sizeof result, dir, "result");
    if (!st && stat(dir, &sb) == 0 && !force)
        st = tt_error(c.ctx, TT_ERR_EXISTS, "%s: exists (use --force to run the demo again there)",
                      dir);
    if (!st)
        st = make_dirs(c.ctx, indir);
    if (!st)
        st = write_input(c.ctx, indir, input, sizeof input);
    if (!st)
        st = tt_job_create(c.ctx, &job);
    if (!st) {
        if (!c.quiet)
            fprintf(stderr, "tubetree demo: input %s\n", input);
        tt_job_set_progress(job, cli_progress, &c);
        st = tt_run(c.ctx, c.params, input, result, force, job);
    }
    if (!st) {
        printf("tubetree demo: the embedded example tree, meshed end to end\n");
        printf("input in %s/\n", indir);
        cli_summary(stdout, job, result, cli_now() - t0);
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
