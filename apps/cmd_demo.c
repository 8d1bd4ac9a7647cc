/* tubetree demo [-o DIR]: the README's main job on the embedded default.
 * Generates the phantom study (DIR/phantom: a DICOM series of a known vessel
 * tree and its truth), runs the whole pipeline on it into DIR/result, and
 * prints where the outputs are with a short summary and the accuracy against
 * the truth.  --example meshes the built-in example tree instead (no CT). */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"
#include "commands.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const tt_param_def own[] = {
    {"example", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "mesh the built-in example tree instead of the phantom CT (no extraction)", "Example", 0,
     TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static const char *const defaults[] = {"output", "tubetree-demo", "caps", "true", NULL};

static const cli_spec spec = {
    "demo", "[-o DIR] [--force] [--example] [options]",
    "The main job on the embedded default: writes the phantom CT study into DIR/phantom\n"
    "(DICOM series + the true tree), runs the whole pipeline on it into DIR/result (surface,\n"
    "centerlines, DICOM surface segmentation, report, preview) and prints where the outputs\n"
    "are, a summary and the accuracy against the truth.  An existing DIR needs --force.",
    "read", "export", {cli_opt_output_dir, own, NULL}, 0, 0, defaults,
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

/* The built-in example tree as DIR/input/example.swc. */
static tt_status write_example(tt_context *ctx, const char *dir, char *input, size_t size)
{
    tt_tree *tree = NULL;
    char indir[4096];
    tt_status st = cli_join(ctx, indir, sizeof indir, dir, "input");
    if (!st)
        st = make_dirs(ctx, indir);
    if (!st)
        st = cli_join(ctx, input, size, indir, "example.swc");
    if (!st)
        st = tt_tree_example(ctx, &tree);
    if (!st)
        st = tt_swc_write(ctx, tree, input,
                          "tubetree example tree (liver-portal-like); space LPS; units mm");
    tt_tree_destroy(tree);
    return st;
}

/* The phantom study as DIR/phantom (built beside it, renamed). */
static tt_status write_phantom(cli *c, const char *dir, char *input, size_t size)
{
    char pdir[4096], tmp[4096];
    tt_status st = cli_join(c->ctx, pdir, sizeof pdir, dir, "phantom");
    char name[64];
    snprintf(name, sizeof name, ".phantom.tmp-%ld-XXXXXX", (long)getpid());
    if (!st)
        st = cli_join(c->ctx, tmp, sizeof tmp, dir, name);
    if (st)
        return st;
    tt_remove_stale_temps(pdir); /* what a killed run left beside it */
    if (!mkdtemp(tmp))
        return tt_error(c->ctx, TT_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    if (!c->quiet)
        fprintf(stderr, "tubetree demo: writing the phantom study (%zu x %zu x %zu voxels) ...\n",
                o.dim[0], o.dim[1], o.dim[2]);
    char series[4096], truth[4096];
    struct stat sb;
    st = cli_join(c->ctx, truth, sizeof truth, pdir, "truth.swc");
    if (!st && stat(pdir, &sb) == 0 && stat(truth, &sb) != 0)
        st = tt_error(c->ctx, TT_ERR_EXISTS, "%s: exists and is not a tubetree phantom; not "
                                             "replacing it", pdir);
    if (!st)
        st = cli_write_phantom(c, &o, tmp, series, sizeof series);
    if (!st)
        st = tt_replace_dir(c->ctx, tmp, pdir);
    if (st)
        cli_remove_tree(tmp);
    if (!st)
        st = cli_join(c->ctx, input, size, pdir, "dicom");
    return st;
}

/* The extracted tree against the phantom's truth (Rotterdam measures). */
static void print_accuracy(cli *c, const tt_job *job, const char *dir)
{
    char truth_path[4096];
    tt_tree *truth = NULL;
    const tt_tree *raw = tt_job_raw_tree(job);
    if (!raw || cli_join(c->ctx, truth_path, sizeof truth_path, dir, "phantom/truth.swc") ||
        tt_swc_read(c->ctx, truth_path, &truth))
        return;
    tt_compare_options co;
    tt_compare_options_default(&co);
    tt_compare_result r;
    if (tt_tree_compare(c->ctx, raw, truth, &co, &r) == TT_OK)
        printf("accuracy vs truth: overlap OV %.1f %%, mean centerline distance %.2f mm, median "
               "radius error %.1f %%, %zu of %zu true branches found\n",
               100 * r.ov, r.mean_distance_mm, 100 * r.radius_error_median, r.ref_branches_found,
               r.ref_branches);
    tt_tree_destroy(truth);
}

int cmd_demo(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    const char *dir = tt_params_string(c.params, "output");
    int force = tt_params_bool(c.params, "force"), example = tt_params_bool(c.params, "example");
    char input[4096], result[4096];
    struct stat sb;
    tt_job *job = NULL;
    double t0 = cli_now();
    tt_status st = cli_join(c.ctx, result, sizeof result, dir, "result");
    if (!st && stat(dir, &sb) == 0 && !force)
        st = tt_error(c.ctx, TT_ERR_EXISTS, "%s: exists (use --force to run the demo again there)",
                      dir);
    if (!st)
        st = make_dirs(c.ctx, dir);
    if (!st)
        st = example ? write_example(c.ctx, dir, input, sizeof input)
                     : write_phantom(&c, dir, input, sizeof input);
    if (!st)
        st = tt_job_create(c.ctx, &job);
    if (!st) {
        tt_job_set_progress(job, cli_progress, &c);
        st = tt_run(c.ctx, c.params, input, result, force, job);
    }
    if (!st) {
        printf("tubetree demo: %s, from CT to surface\n",
               example ? "the built-in example tree" : "the phantom study");
        printf("input:   %s\n", input);
        cli_summary(stdout, job, result, cli_now() - t0);
        if (!example)
            print_accuracy(&c, job, dir);
    }
    rc = cli_fail(&c, st);
    tt_job_destroy(job);
    cli_end(&c);
    return rc;
}
