/* Atomic output files: write to a temporary name beside the target, rename at
 * the end.  A failed run leaves no partial file. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/mesher.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

tt_status tt_temp_path(tt_context *ctx, const char *path, char **tmp_path)
{
    *tmp_path = NULL;
    tt_remove_stale_temps(path);
    size_t len = strlen(path);
    /* keep the extension last: writers that dispatch on it (VTK) still work */
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash))
        dot = path + len;
    char *t = tt_alloc(ctx, len + 32);
    if (!t)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    for (unsigned attempt = 0; attempt < 100; attempt++) {
        snprintf(t, len + 32, "%.*s.tmp-%ld-%u%s", (int)(dot - path), path, (long)getpid(), attempt,
                 dot);
        if (access(t, F_OK) != 0) {
            *tmp_path = t;
            return TT_OK;
        }
    }
    tt_free(ctx, t);
    return tt_error(ctx, TT_ERR_IO, "%s: cannot find a free temporary name beside it", path);
}

tt_status tt_rename_into_place(tt_context *ctx, const char *tmp_path, const char *path)
{
    if (rename(tmp_path, path) != 0) {
        int e = errno;
        remove(tmp_path);
        return tt_error(ctx, TT_ERR_IO, "%s: cannot rename the finished file into place: %s", path,
                        strerror(e));
    }
    return TT_OK;
}

static char *dup_str(tt_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = tt_alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

tt_status tt_output_open(tt_context *ctx, const char *path, tt_output *out)
{
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    tt_status st = tt_temp_path(ctx, path, &out->tmp_path);
    if (st)
        return st;
    out->path = dup_str(ctx, path);
    if (!out->path) {
        tt_output_abort(out);
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    }
    FILE *f = fopen(out->tmp_path, "wb");
    if (!f) {
        int e = errno;
        tt_output_abort(out);
        return tt_error(ctx, TT_ERR_IO, "%s: cannot create: %s", path, strerror(e));
    }
    out->file = f;
    return TT_OK;
}

tt_status tt_output_commit(tt_output *out)
{
    tt_context *ctx = out->ctx;
    FILE *f = out->file;
    out->file = NULL;
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        tt_status st = tt_error(ctx, TT_ERR_IO, "%s: write failed (disk full?)", out->path);
        tt_output_abort(out);
        return st;
    }
    tt_status st = tt_rename_into_place(ctx, out->tmp_path, out->path);
    tt_free(ctx, out->tmp_path);
    tt_free(ctx, out->path);
    out->tmp_path = out->path = NULL;
    return st;
}

void tt_output_abort(tt_output *out)
{
    if (!out || !out->ctx)
        return;
    if (out->file)
        fclose(out->file);
    out->file = NULL;
    if (out->tmp_path)
        remove(out->tmp_path);
    tt_free(out->ctx, out->tmp_path);
    tt_free(out->ctx, out->path);
    out->tmp_path = out->path = NULL;
}

/* The one clock of the library (see mesher.h).  It lives here, among the
 * other POSIX-facing helpers, until it can have a file of its own. */
double tt_clock_seconds(void)
{
    struct timespec ts;
#ifdef CLOCK_MONOTONIC
    if (clock_gettime(CLOCK_MONOTONIC, &ts) == 0)
        return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
#endif
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
