/* The VTK readers, in this process or (isolation enabled, extraction.h) in a
 * child whose result comes back through isolate.c: centerline polylines as
 * their arrays, meshes as their counts and arrays. */
#include "vtk_isolated.h"

#include "tubetree/extraction.h"
#include "vtk_centerlines.h"
#include "vtk_io.h"

#include <string.h>

typedef struct lines_job {
    const char *path, *radius_array;
    size_t *npaths, **offsets;
    double **xyz, **radius;
} lines_job;

static tt_status lines_child(tt_context *ctx, void *arg, int fd)
{
    lines_job *j = arg;
    tt_status st = tt_vtk_read_lines(ctx, j->path, j->radius_array, j->npaths, j->offsets,
                                     j->xyz, j->radius);
    if (st)
        return st;
    uint64_t n = *j->npaths, total = (*j->offsets)[n];
    if (!(st = tt_fd_write_(ctx, fd, &n, sizeof n)) &&
        !(st = tt_fd_write_(ctx, fd, *j->offsets, (n + 1) * sizeof(size_t))) &&
        !(st = tt_fd_write_(ctx, fd, *j->xyz, 3 * total * sizeof(double))))
        st = tt_fd_write_(ctx, fd, *j->radius, total * sizeof(double));
    /* the child exits, but leak checkers (valgrind) follow it */
    tt_free(ctx, *j->offsets);
    tt_free(ctx, *j->xyz);
    tt_free(ctx, *j->radius);
    return st;
}

static tt_status lines_load(tt_context *ctx, void *arg, int fd)
{
    lines_job *j = arg;
    uint64_t n = 0;
    tt_status st = tt_fd_read_(ctx, fd, &n, sizeof n);
    if (st)
        return st;
    size_t *off = tt_calloc(ctx, (size_t)n + 1, sizeof *off);
    if (!off)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %llu paths", j->path,
                        (unsigned long long)n);
    double *x = NULL, *r = NULL;
    if (!(st = tt_fd_read_(ctx, fd, off, ((size_t)n + 1) * sizeof *off))) {
        size_t total = off[n];
        x = tt_calloc(ctx, 3 * (total ? total : 1), sizeof(double));
        r = tt_calloc(ctx, total ? total : 1, sizeof(double));
        if (!x || !r)
            st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", j->path, total);
        else if (!(st = tt_fd_read_(ctx, fd, x, 3 * total * sizeof(double))))
            st = tt_fd_read_(ctx, fd, r, total * sizeof(double));
    }
    if (st) {
        tt_free(ctx, off);
        tt_free(ctx, x);
        tt_free(ctx, r);
        return st;
    }
    *j->npaths = (size_t)n;
    *j->offsets = off;
    *j->xyz = x;
    *j->radius = r;
    return TT_OK;
}

tt_status tt_vtk_read_lines_guarded_(tt_context *ctx, const char *path, const char *radius_array,
                                     size_t *npaths, size_t **offsets, double **xyz,
                                     double **radius)
{
    if (!tt_isolated_enabled_())
        return tt_vtk_read_lines(ctx, path, radius_array, npaths, offsets, xyz, radius);
    *npaths = 0;
    *offsets = NULL;
    *xyz = *radius = NULL;
    lines_job j = {path, radius_array, npaths, offsets, xyz, radius};
    return tt_isolated_(ctx, path, "VTK", "VTK XML PolyData", lines_child, lines_load, &j);
}

typedef struct mesh_job {
    const char *path;
    int format;
    tt_mesh *out;
    char *space;
} mesh_job;

static tt_status mesh_child(tt_context *ctx, void *arg, int fd)
{
    mesh_job *j = arg;
    tt_mesh m;
    tt_mesh_init(&m);
    char space[8];
    memset(space, 0, sizeof space);
    tt_status st = tt_vtk_read(ctx, j->path, (tt_vtk_format)j->format, &m, space);
    if (!st && !(st = tt_fd_write_(ctx, fd, space, sizeof space)))
        st = tt_fd_write_mesh_(ctx, fd, &m);
    tt_mesh_free(&m); /* the child exits, but leak checkers (valgrind) follow it */
    return st;
}

static tt_status mesh_load(tt_context *ctx, void *arg, int fd)
{
    mesh_job *j = arg;
    char space[8];
    tt_status st = tt_fd_read_(ctx, fd, space, sizeof space);
    if (!st)
        st = tt_fd_read_mesh_(ctx, fd, j->path, j->out);
    if (!st && j->space)
        memcpy(j->space, space, sizeof space);
    return st;
}

tt_status tt_vtk_read_guarded_(tt_context *ctx, const char *path, int format, tt_mesh *out,
                               char *space)
{
    if (!tt_isolated_enabled_())
        return tt_vtk_read(ctx, path, (tt_vtk_format)format, out, space);
    static const char *const names[] = {"VTK XML PolyData", "legacy VTK", "STL"};
    mesh_job j = {path, format, out, space};
    return tt_isolated_(ctx, path, "VTK", names[format >= 0 && format < 3 ? format : 0],
                        mesh_child, mesh_load, &j);
}
