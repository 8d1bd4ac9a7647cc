/* tt_volume_read / tt_volume_write: what kind of input it is (a DICOM
 * directory or file, or a NIfTI/NRRD/MetaImage volume) and the checks
 * around ITK's reader (limits before allocation, messages naming the file). */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/extraction.h"

#include "dicom_series.h"
#include "itk_io.h"
#include "volume_check.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void tt_read_options_default(tt_read_options *opt)
{
    memset(opt, 0, sizeof *opt);
}

static int ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return 0;
    for (size_t i = 0; i < m; ++i)
        if (tolower((unsigned char)s[n - m + i]) != suffix[i])
            return 0;
    return 1;
}

/* Formats ITK reads (the rest is tried as DICOM). */
static int is_volume_file(const char *p)
{
    static const char *const ext[] = {".nii", ".nii.gz", ".hdr", ".img", ".img.gz",
                                      ".nrrd", ".nhdr", ".mha", ".mhd"};
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; ++i)
        if (ends_with_ci(p, ext[i]))
            return 1;
    return 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void free_list(tt_context *ctx, char **list, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        tt_free(ctx, list[i]);
    tt_free(ctx, list);
}

#define LIST_MAX_FILES 200000u /* a study folder, not a whole archive */
#define LIST_MAX_DEPTH 8

typedef struct path_list {
    char **v;
    unsigned char *depth; /* only for the directory queue */
    size_t n, cap;
} path_list;

static tt_status push_path(tt_context *ctx, path_list *l, char *p, unsigned char depth)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 64;
        char **nv = tt_realloc(ctx, l->v, nc * sizeof *nv);
        if (!nv)
            return TT_ERR_NOMEM;
        l->v = nv;
        unsigned char *nd = tt_realloc(ctx, l->depth, nc);
        if (!nd)
            return TT_ERR_NOMEM;
        l->depth = nd;
        l->cap = nc;
    }
    l->depth[l->n] = depth;
    l->v[l->n++] = p;
    return TT_OK;
}

/* The regular files (not hidden) under a directory and its subdirectories
 * (a study folder with one folder per series), full paths, sorted.  An
 * explicit queue, no recursion. */
static tt_status list_dir(tt_context *ctx, const char *dir, char ***out, size_t *count)
{
    *out = NULL;
    *count = 0;
    path_list files = {0}, dirs = {0};
    tt_status st = TT_OK;
    size_t dlen0 = strlen(dir);
    char *first = tt_alloc(ctx, dlen0 + 1);
    if (!first || push_path(ctx, &dirs, first, 0) != TT_OK) {
        tt_free(ctx, first);
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", dir);
        goto done;
    }
    memcpy(first, dir, dlen0 + 1);
    for (size_t q = 0; q < dirs.n && !st; ++q) {
        const char *d = dirs.v[q];
        DIR *dp = opendir(d);
        if (!dp) {
            if (q == 0)
                st = tt_error(ctx, TT_ERR_IO, "%s: cannot open the directory: %s", d,
                              strerror(errno));
            else
                tt_warn(ctx, "%s: cannot open the directory: %s", d, strerror(errno));
            continue;
        }
        size_t dlen = strlen(d);
        struct dirent *e;
        while (!st && (e = readdir(dp)) != NULL) {
            if (e->d_name[0] == '.')
                continue;
            size_t len = dlen + 1 + strlen(e->d_name) + 1;
            char *p = tt_alloc(ctx, len);
            if (!p) {
                st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", dir);
                break;
            }
            snprintf(p, len, "%s%s%s", d, dlen && d[dlen - 1] == '/' ? "" : "/", e->d_name);
            /* linked directories are not followed (no loops), linked files are */
            struct stat sb;
            int is_dir = lstat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
            int is_file = !is_dir && stat(p, &sb) == 0 && S_ISREG(sb.st_mode);
            if (is_file && files.n >= LIST_MAX_FILES) {
                tt_free(ctx, p);
                st = tt_error(ctx, TT_ERR_LIMIT,
                              "%s: more than %u files below it; point at the study or series "
                              "folder",
                              dir, LIST_MAX_FILES);
                break;
            }
            tt_status pst = TT_OK;
            if (is_file)
                pst = push_path(ctx, &files, p, 0);
            else if (is_dir && dirs.depth[q] < LIST_MAX_DEPTH)
                pst = push_path(ctx, &dirs, p, (unsigned char)(dirs.depth[q] + 1));
            else
                tt_free(ctx, p);
            if (pst) {
                tt_free(ctx, p);
                st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", dir);
            }
        }
        closedir(dp);
    }
done:
    free_list(ctx, dirs.v, dirs.n);
    tt_free(ctx, dirs.depth);
    tt_free(ctx, files.depth);
    if (st) {
        free_list(ctx, files.v, files.n);
        return st;
    }
    if (files.n)
        qsort(files.v, files.n, sizeof *files.v, cmp_str);
    *out = files.v;
    *count = files.n;
    return TT_OK;
}

static tt_status read_dicom_dir(tt_context *ctx, const char *dir, const char *only_file,
                                const tt_read_options *opt, tt_volume *out)
{
    char **list = NULL;
    size_t n = 0;
    tt_status st = list_dir(ctx, dir, &list, &n);
    if (st)
        return st;
    if (n == 0) {
        tt_free(ctx, list);
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: the directory holds no files", dir);
    }
    st = tt_dicom_read_(ctx, dir, (const char *const *)list, n, only_file, opt, out);
    free_list(ctx, list, n);
    return st;
}

/* ITK's failure as a plain message naming the file and the formats read. */
static tt_status itk_failed(tt_context *ctx, const char *path, int rc, const char *err)
{
    if (rc == TT_ADAPTER_NOMEM)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory reading it", path);
    char plain[512];
    tt_plain_library_message_(err, plain, sizeof plain);
    return tt_error(ctx, TT_ERR_PARSE, "%s: cannot read it: %s (%s)", path, plain,
                    TT_VOLUME_FORMATS);
}

static tt_status read_itk_volume(tt_context *ctx, const char *path, tt_volume *out)
{
    char err[512] = "";
    size_t dim[3];
    double origin[3], spacing[3], dir[9];
    unsigned comps = 0;
    uint64_t bytes = 0;
    tt_status st = tt_volume_file_sniff_(ctx, path);
    if (st)
        return st;
    int rc = tt_itk_image_info(path, dim, origin, spacing, dir, &comps, &bytes, err, sizeof err);
    if (rc)
        return itk_failed(ctx, path, rc, err);
    if (comps != 1)
        return tt_error(ctx, TT_ERR_UNSUPPORTED, "%s: %u values per voxel; a CT volume has one",
                        path, comps);
    for (int a = 0; a < 3; ++a)
        if (!(spacing[a] > 0) || !isfinite(spacing[a]) || !isfinite(origin[a]))
            return tt_error(ctx, TT_ERR_INVALID, "%s: invalid spacing or origin on axis %d", path, a);
    /* the limit before any allocation: headers may declare anything */
    uint64_t limit = tt_context_limit(ctx, TT_LIMIT_VOXELS);
    if ((uint64_t)dim[0] * dim[1] > limit || (uint64_t)dim[0] * dim[1] * dim[2] > limit)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu x %zu x %zu voxels exceed the voxel limit %llu",
                        path, dim[0], dim[1], dim[2], (unsigned long long)limit);
    /* a header without (all of) its data: refused before allocating */
    if ((st = tt_volume_file_data_check_(ctx, path, bytes)) != TT_OK)
        return st;
    tt_volume v;
    tt_volume_init(&v);
    st = tt_volume_alloc(ctx, &v, dim, origin, spacing, dir);
    if (st) { /* the message is the context's own buffer: copy it first */
        char why[512];
        snprintf(why, sizeof why, "%s", tt_context_message(ctx));
        return tt_error(ctx, st, "%s: %s", path, why);
    }
    rc = tt_itk_image_read(path, dim, v.data, err, sizeof err);
    if (rc) {
        tt_volume_free(&v);
        return itk_failed(ctx, path, rc, err);
    }
    if ((st = tt_volume_meta_create(ctx, &v.meta)) != TT_OK) {
        tt_volume_free(&v);
        return st;
    }
    size_t len = strlen(path) + 1;
    v.meta->source_path = tt_alloc(ctx, len);
    if (!v.meta->source_path) {
        tt_volume_free(&v);
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    }
    memcpy(v.meta->source_path, path, len);
    v.meta->source_slices = dim[2];
    tt_volume_free(out);
    *out = v;
    return TT_OK;
}

/* In this process (tt_volume_read in volume_isolated.c may run it in a child). */
tt_status tt_volume_read_here_(tt_context *ctx, const char *path, const tt_read_options *opt,
                               tt_volume *out)
{
    tt_read_options defaults;
    if (!opt) {
        tt_read_options_default(&defaults);
        opt = &defaults;
    }
    if (!path || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_read: NULL argument");
    struct stat sb;
    if (stat(path, &sb) != 0)
        return tt_error(ctx, TT_ERR_IO, "%s: %s", path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return read_dicom_dir(ctx, path, NULL, opt, out);
    if (!S_ISREG(sb.st_mode))
        return tt_error(ctx, TT_ERR_IO, "%s: not a file or directory", path);
    if (sb.st_size == 0)
        return tt_error(ctx, TT_ERR_PARSE, "%s: empty file", path);
    if (is_volume_file(path))
        return read_itk_volume(ctx, path, out);
    /* one DICOM file: the series it belongs to, from its directory */
    char *dir = NULL;
    const char *slash = strrchr(path, '/');
    size_t dlen = slash ? (size_t)(slash - path) : 1;
    dir = tt_alloc(ctx, dlen + 1);
    if (!dir)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    if (slash) {
        memcpy(dir, path, dlen);
        if (dlen == 0)
            dir[dlen++] = '/';
    } else {
        dir[0] = '.';
    }
    dir[dlen] = 0;
    /* the listing builds "dir/name": name the file the same way */
    const char *base = slash ? slash + 1 : path;
    size_t flen = strlen(dir) + 1 + strlen(base) + 1;
    char *file = tt_alloc(ctx, flen);
    if (!file) {
        tt_free(ctx, dir);
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    }
    snprintf(file, flen, "%s%s%s", dir, dir[strlen(dir) - 1] == '/' ? "" : "/", base);
    tt_status st = read_dicom_dir(ctx, dir, file, opt, out);
    tt_free(ctx, file);
    tt_free(ctx, dir);
    return st;
}

/* "<dir>/.<base>.tmp-<pid>-<n><ext>" keeping double extensions (.nii.gz) so
 * that ITK picks the same format. */
static tt_status temp_name(tt_context *ctx, const char *path, char **out)
{
    static const char *const ext[] = {".nii.gz", ".nii", ".nrrd", ".mha"};
    const char *e = NULL;
    for (size_t i = 0; i < sizeof ext / sizeof ext[0] && !e; ++i)
        if (ends_with_ci(path, ext[i]))
            e = path + strlen(path) - strlen(ext[i]);
    if (!e)
        return tt_error(ctx, TT_ERR_USAGE,
                        "%s: unknown volume format (write .nii, .nii.gz, .nrrd or .mha)", path);
    size_t len = strlen(path) + 48;
    char *t = tt_alloc(ctx, len);
    if (!t)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    for (unsigned attempt = 0; attempt < 100; ++attempt) {
        snprintf(t, len, "%.*s.tmp-%ld-%u%s", (int)(e - path), path, (long)getpid(), attempt, e);
        if (access(t, F_OK) != 0) {
            *out = t;
            return TT_OK;
        }
    }
    tt_free(ctx, t);
    return tt_error(ctx, TT_ERR_IO, "%s: cannot find a free temporary name beside it", path);
}

/* tt_volume_write and tt_labelmap_write: float voxels or uint8 labels
 * (labels != NULL) on vol's grid, through a temporary name. */
static tt_status write_volume(tt_context *ctx, const tt_volume *vol, const uint8_t *labels,
                              const char *path)
{
    uint64_t bytes = (uint64_t)tt_volume_voxel_count(vol) * (labels ? 1 : sizeof(float));
    if (bytes > tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES))
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %llu bytes exceed the output limit", path,
                        (unsigned long long)bytes);
    char *tmp = NULL;
    tt_status st = temp_name(ctx, path, &tmp);
    if (st)
        return st;
    char err[512] = "";
    int rc = labels ? tt_itk_label_write(tmp, labels, vol->dim, vol->origin, vol->spacing,
                                         vol->direction, err, sizeof err)
                    : tt_itk_image_write(tmp, vol->data, vol->dim, vol->origin, vol->spacing,
                                         vol->direction, err, sizeof err);
    if (rc) {
        remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_IO, "%s: %s", path,
                        err);
    }
    st = tt_rename_into_place(ctx, tmp, path);
    tt_free(ctx, tmp);
    return st;
}

tt_status tt_volume_write(tt_context *ctx, const tt_volume *vol, const char *path)
{
    if (!vol || !vol->data || !path)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_write: empty volume or NULL path");
    return write_volume(ctx, vol, NULL, path);
}

tt_status tt_labelmap_write(tt_context *ctx, const tt_volume *grid, const uint8_t *labels,
                            const char *path)
{
    if (!grid || !labels || !path || tt_volume_voxel_count(grid) == 0)
        return tt_error(ctx, TT_ERR_USAGE, "tt_labelmap_write: empty grid, no labels or NULL path");
    return write_volume(ctx, grid, labels, path);
}
