/* tt_run: input path -> a complete output directory, built under a temporary
 * name beside it and renamed into place at the end (tt_replace_dir, which the
 * CLI's phantom and demo directories use as well). */
#define _XOPEN_SOURCE 700
#include "stages.h"
#include "tubetree/pipeline.h"

#include <errno.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

/* Remove a directory tree that this run created. */
static void remove_tree(const char *dir)
{
    nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* 1 when dir is empty or holds a tubetree report (a previous run's output):
 * the only directories --force replaces. */
static int replaceable(const char *dir)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", dir, TT_OUT_REPORT);
    if (access(p, F_OK) == 0)
        return 1;
    return rmdir(dir) == 0 ? (mkdir(dir, 0777), 1) : 0;
}

/* A new directory "<outdir>.<tag>-XXXXXX" in *out; the error (NOMEM or IO,
 * with `what` in the message) otherwise. */
static tt_status make_sibling(tt_context *ctx, const char *outdir, const char *tag,
                              const char *what, char **out)
{
    *out = NULL;
    size_t n = strlen(outdir);
    while (n > 1 && outdir[n - 1] == '/')
        n--;
    char *t = tt_alloc(ctx, n + 32);
    if (!t)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", outdir);
    /* the pid lets a later run clear it if this process dies (tt_remove_stale_temps) */
    snprintf(t, n + 32, "%.*s.%s-%ld-XXXXXX", (int)n, outdir, tag, (long)getpid());
    if (!mkdtemp(t)) {
        int e = errno;
        tt_free(ctx, t);
        return tt_error(ctx, TT_ERR_IO, "%s: %s: %s", outdir, what, strerror(e));
    }
    mode_t um = umask(0); /* mkdtemp makes 0700; the output gets the usual mode */
    umask(um);
    chmod(t, 0777 & ~um);
    *out = t;
    return TT_OK;
}

tt_status tt_replace_dir(tt_context *ctx, const char *tmp, const char *dir)
{
    mode_t um = umask(0); /* mkdtemp made it 0700; the output gets the usual mode */
    umask(um);
    chmod(tmp, 0777 & ~um);
    struct stat sb;
    char *old = NULL;
    tt_status st = TT_OK;
    if (stat(dir, &sb) == 0) { /* move the old one aside, then the new one in */
        st = make_sibling(ctx, dir, "old", "cannot move the old output aside", &old);
        if (!st && rename(dir, old) != 0) {
            st = tt_error(ctx, TT_ERR_IO, "%s: cannot move the old output aside: %s", dir,
                          strerror(errno));
            rmdir(old);
        }
    }
    if (!st && rename(tmp, dir) != 0) {
        st = tt_error(ctx, TT_ERR_IO, "%s: cannot rename the finished directory into place: %s",
                      dir, strerror(errno));
        if (old)
            rename(old, dir); /* put the old output back */
    }
    if (!st && old)
        remove_tree(old);
    tt_free(ctx, old);
    return st;
}

tt_status tt_run(tt_context *ctx, const tt_params *params, const char *input,
                 const char *outdir, int force, tt_job *job)
{
    struct stat sb;
    if (!input || !*input)
        return tt_error(ctx, TT_ERR_USAGE, "no input given");
    if (!outdir || !*outdir)
        return tt_error(ctx, TT_ERR_USAGE, "no output directory given");
    if (stat(input, &sb) != 0)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", input, strerror(errno));
    tt_remove_stale_temps(outdir); /* what a killed run left beside it */
    int exists = stat(outdir, &sb) == 0;
    if (exists && !S_ISDIR(sb.st_mode))
        return tt_error(ctx, TT_ERR_EXISTS, "%s: exists and is not a directory", outdir);
    if (exists && !force)
        return tt_error(ctx, TT_ERR_EXISTS,
                        "%s: the output directory exists (use --force to replace it)", outdir);
    if (exists && !replaceable(outdir))
        return tt_error(ctx, TT_ERR_EXISTS,
                        "%s: exists and is not a tubetree output directory (no %s); not "
                        "replacing it",
                        outdir, TT_OUT_REPORT);

    tt_status st = tt_job_set_input(job, input);
    if (st)
        return st;
    char *tmp = NULL;
    st = make_sibling(ctx, outdir, "tmp", "cannot create a temporary directory beside it", &tmp);
    if (st)
        return st;
    st = tt_job_set_outdir(job, tmp);
    if (!st)
        st = tt_pipeline_run(ctx, params, NULL, NULL, job);
    if (!st) { /* the report names the final paths */
        char path[4096], final[4096];
        if ((size_t)snprintf(path, sizeof path, "%s/%s", tmp, TT_OUT_REPORT) >= sizeof path ||
            (size_t)snprintf(final, sizeof final, "%s/%s", outdir, TT_OUT_REPORT) >= sizeof final)
            st = tt_error(ctx, TT_ERR_USAGE, "%s: path too long", outdir);
        if (!st)
            st = tt_job_rebase_files_(job, tmp, outdir);
        if (!st)
            st = tt_job_add_file(job, final);
        if (!st)
            st = tt_write_report(ctx, job, params, path);
    }
    if (!st)
        st = tt_replace_dir(ctx, tmp, outdir);
    if (st) {
        remove_tree(tmp);
        tt_job_set_outdir(job, NULL);
    } else {
        st = tt_job_set_outdir(job, outdir);
    }
    tt_free(ctx, tmp);
    return st;
}
