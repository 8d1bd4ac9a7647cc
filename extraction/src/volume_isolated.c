/* tt_volume_read: in this process, or with isolation enabled (isolate.c)
 * in a child whose volume comes back as its geometry, its voxels and its
 * meta (the fixed fields, then the UIDs, the source path and the notes). */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/extraction.h"

#include <string.h>
#include <strings.h>
#include <sys/stat.h>

tt_status tt_volume_read_here_(tt_context *ctx, const char *path, const tt_read_options *opt,
                               tt_volume *out);

typedef struct job {
    const char *path;
    const tt_read_options *opt;
    tt_volume *out;
} job;

typedef struct geometry {
    uint64_t dim[3];
    double origin[3], spacing[3], direction[9];
    uint64_t has_meta, path_len, notes_len;
} geometry;

static tt_status child(tt_context *ctx, void *arg, int fd)
{
    job *j = arg;
    tt_volume v;
    tt_volume_init(&v);
    tt_status st = tt_volume_read_here_(ctx, j->path, j->opt, &v);
    if (st)
        return st;
    geometry g;
    memset(&g, 0, sizeof g);
    for (int i = 0; i < 3; ++i)
        g.dim[i] = v.dim[i];
    memcpy(g.origin, v.origin, sizeof g.origin);
    memcpy(g.spacing, v.spacing, sizeof g.spacing);
    memcpy(g.direction, v.direction, sizeof g.direction);
    const tt_volume_meta *m = v.meta;
    g.has_meta = m != NULL;
    g.path_len = m && m->source_path ? strlen(m->source_path) : 0;
    g.notes_len = m && m->notes ? strlen(m->notes) : 0;
    st = tt_fd_write_(ctx, fd, &g, sizeof g);
    if (!st)
        st = tt_fd_write_(ctx, fd, v.data, tt_volume_voxel_count(&v) * sizeof(float));
    if (!st && m) {
        st = tt_fd_write_(ctx, fd, m, sizeof *m);
        if (!st && m->instance_count)
            st = tt_fd_write_(ctx, fd, m->sop_instance_uids, m->instance_count * TT_UID_SIZE);
        if (!st && g.path_len)
            st = tt_fd_write_(ctx, fd, m->source_path, g.path_len);
        if (!st && g.notes_len)
            st = tt_fd_write_(ctx, fd, m->notes, g.notes_len);
    }
    tt_volume_free(&v); /* the child exits, but leak checkers (valgrind) follow it */
    return st;
}

/* A string of n bytes from fd into *s (NULL when n is 0). */
static tt_status text(tt_context *ctx, int fd, uint64_t n, char **s)
{
    *s = NULL;
    if (!n)
        return TT_OK;
    if (n > ((uint64_t)1 << 32) || !(*s = tt_alloc(ctx, (size_t)n + 1)))
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory for the volume's description");
    (*s)[n] = 0;
    return tt_fd_read_(ctx, fd, *s, (size_t)n);
}

static tt_status load_meta(tt_context *ctx, int fd, const geometry *g, tt_volume_meta **out)
{
    tt_volume_meta *m = NULL;
    tt_status st = tt_volume_meta_create(ctx, &m);
    if (st)
        return st;
    tt_context *owner = m->ctx_;
    st = tt_fd_read_(ctx, fd, m, sizeof *m);
    m->ctx_ = owner;
    m->sop_instance_uids = m->source_path = m->notes = NULL;
    size_t count = st ? 0 : m->instance_count;
    m->instance_count = 0;
    if (!st && count) {
        if (!(m->sop_instance_uids = tt_calloc(ctx, count, TT_UID_SIZE)))
            st = tt_error(ctx, TT_ERR_NOMEM, "out of memory for %zu UIDs", count);
        else if (!(st = tt_fd_read_(ctx, fd, m->sop_instance_uids, count * TT_UID_SIZE)))
            m->instance_count = count;
    }
    if (!st)
        st = text(ctx, fd, g->path_len, &m->source_path);
    if (!st)
        st = text(ctx, fd, g->notes_len, &m->notes);
    if (st) {
        tt_volume_meta_free(m);
        return st;
    }
    *out = m;
    return TT_OK;
}

static tt_status load(tt_context *ctx, void *arg, int fd)
{
    job *j = arg;
    geometry g;
    tt_status st = tt_fd_read_(ctx, fd, &g, sizeof g);
    if (st)
        return st;
    size_t dim[3] = {(size_t)g.dim[0], (size_t)g.dim[1], (size_t)g.dim[2]};
    tt_volume v;
    tt_volume_init(&v);
    if ((st = tt_volume_alloc(ctx, &v, dim, g.origin, g.spacing, g.direction)))
        return st;
    st = tt_fd_read_(ctx, fd, v.data, tt_volume_voxel_count(&v) * sizeof(float));
    if (!st && g.has_meta)
        st = load_meta(ctx, fd, &g, &v.meta);
    if (st) {
        tt_volume_free(&v);
        return st;
    }
    tt_volume_free(j->out);
    *j->out = v;
    return TT_OK;
}

tt_status tt_volume_read(tt_context *ctx, const char *path, const tt_read_options *opt,
                         tt_volume *out)
{
    if (!tt_isolated_enabled_() || !path || !out)
        return tt_volume_read_here_(ctx, path, opt, out);
    struct stat sb;
    int dicom = stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
    if (!dicom) {
        const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
        dicom = !dot || (slash && dot < slash) || !strcasecmp(dot, ".dcm");
    }
    job j = {path, opt, out};
    return tt_isolated_(ctx, path, dicom ? "DICOM (GDCM)" : "ITK", dicom ? "DICOM" :
                        "NIfTI, NRRD or MetaImage", child, load, &j);
}
