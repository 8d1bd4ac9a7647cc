/* tt_volume: allocation, index <-> LPS, trilinear sampling, and the source
 * identity (tt_volume_meta). */
#include "tubetree/extraction.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void tt_volume_init(tt_volume *vol)
{
    if (vol)
        memset(vol, 0, sizeof *vol);
}

void tt_volume_free(tt_volume *vol)
{
    if (!vol)
        return;
    if (vol->ctx_)
        tt_free(vol->ctx_, vol->data);
    tt_volume_meta_free(vol->meta);
    memset(vol, 0, sizeof *vol);
}

size_t tt_volume_voxel_count(const tt_volume *vol)
{
    return vol ? vol->dim[0] * vol->dim[1] * vol->dim[2] : 0;
}

static double det3(const double m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/* Inverse of a 3x3 row-major matrix; 0 when singular. */
static int inverse3(const double m[9], double inv[9])
{
    double d = det3(m);
    if (!(fabs(d) > 1e-12) || !isfinite(d))
        return 0;
    inv[0] = (m[4] * m[8] - m[5] * m[7]) / d;
    inv[1] = (m[2] * m[7] - m[1] * m[8]) / d;
    inv[2] = (m[1] * m[5] - m[2] * m[4]) / d;
    inv[3] = (m[5] * m[6] - m[3] * m[8]) / d;
    inv[4] = (m[0] * m[8] - m[2] * m[6]) / d;
    inv[5] = (m[2] * m[3] - m[0] * m[5]) / d;
    inv[6] = (m[3] * m[7] - m[4] * m[6]) / d;
    inv[7] = (m[1] * m[6] - m[0] * m[7]) / d;
    inv[8] = (m[0] * m[4] - m[1] * m[3]) / d;
    return 1;
}

tt_status tt_volume_alloc(tt_context *ctx, tt_volume *vol, const size_t dim[3],
                          const double origin[3], const double spacing[3],
                          const double direction[9])
{
    static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (!vol || !dim || !spacing)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_alloc: NULL argument");
    if (!direction)
        direction = identity;
    uint64_t n = 1;
    for (int a = 0; a < 3; ++a) {
        if (dim[a] == 0)
            return tt_error(ctx, TT_ERR_INVALID, "volume: dimension %d is 0", a);
        if (!(spacing[a] > 0) || !isfinite(spacing[a]))
            return tt_error(ctx, TT_ERR_INVALID, "volume: spacing %g on axis %d is not positive",
                            spacing[a], a);
        if (origin && !isfinite(origin[a]))
            return tt_error(ctx, TT_ERR_INVALID, "volume: origin is not finite");
        if (n > UINT64_MAX / dim[a])
            return tt_error(ctx, TT_ERR_LIMIT, "volume: %zu x %zu x %zu voxels overflow",
                            dim[0], dim[1], dim[2]);
        n *= dim[a];
    }
    double inv[9];
    if (!inverse3(direction, inv))
        return tt_error(ctx, TT_ERR_INVALID, "volume: direction matrix is singular");
    uint64_t limit = tt_context_limit(ctx, TT_LIMIT_VOXELS);
    if (n > limit || n > SIZE_MAX / sizeof(float))
        return tt_error(ctx, TT_ERR_LIMIT,
                        "volume: %zu x %zu x %zu = %llu voxels exceed the voxel limit %llu",
                        dim[0], dim[1], dim[2], (unsigned long long)n,
                        (unsigned long long)limit);
    float *data = tt_calloc(ctx, (size_t)n, sizeof(float));
    if (!data)
        return tt_error(ctx, TT_ERR_NOMEM, "volume: out of memory for %llu voxels",
                        (unsigned long long)n);
    tt_volume_free(vol);
    for (int a = 0; a < 3; ++a) {
        vol->dim[a] = dim[a];
        vol->origin[a] = origin ? origin[a] : 0.0;
        vol->spacing[a] = spacing[a];
    }
    memcpy(vol->direction, direction, sizeof vol->direction);
    vol->data = data;
    vol->ctx_ = ctx;
    return TT_OK;
}

tt_status tt_volume_copy(tt_context *ctx, const tt_volume *src, tt_volume *dst)
{
    if (!src || !dst || !src->data)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_copy: empty source");
    tt_volume tmp;
    tt_volume_init(&tmp);
    tt_status st = tt_volume_alloc(ctx, &tmp, src->dim, src->origin, src->spacing,
                                   src->direction);
    if (st)
        return st;
    memcpy(tmp.data, src->data, tt_volume_voxel_count(src) * sizeof(float));
    if (src->meta && (st = tt_volume_meta_copy(ctx, src->meta, &tmp.meta)) != TT_OK) {
        tt_volume_free(&tmp);
        return st;
    }
    tt_volume_free(dst);
    *dst = tmp;
    return TT_OK;
}

void tt_volume_index_to_lps(const tt_volume *vol, const double ijk[3], double lps[3])
{
    double s[3] = {ijk[0] * vol->spacing[0], ijk[1] * vol->spacing[1], ijk[2] * vol->spacing[2]};
    for (int r = 0; r < 3; ++r)
        lps[r] = vol->origin[r] + vol->direction[3 * r] * s[0] +
                 vol->direction[3 * r + 1] * s[1] + vol->direction[3 * r + 2] * s[2];
}

int tt_volume_lps_to_index(const tt_volume *vol, const double lps[3], double ijk[3])
{
    double inv[9];
    if (!inverse3(vol->direction, inv))
        return 0;
    double d[3] = {lps[0] - vol->origin[0], lps[1] - vol->origin[1], lps[2] - vol->origin[2]};
    for (int r = 0; r < 3; ++r)
        ijk[r] = (inv[3 * r] * d[0] + inv[3 * r + 1] * d[1] + inv[3 * r + 2] * d[2]) /
                 vol->spacing[r];
    return 1;
}

float tt_volume_sample(const tt_volume *vol, const double ijk[3], float outside)
{
    size_t i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        double x = ijk[a];
        double hi = (double)(vol->dim[a] - 1);
        /* points on the border planes (up to rounding) are inside */
        if (!(x >= -1e-6 && x <= hi + 1e-6))
            return outside;
        x = x < 0 ? 0 : x > hi ? hi : x;
        double fl = floor(x);
        if (fl >= hi && vol->dim[a] > 1)
            fl = hi - 1.0;
        if (vol->dim[a] == 1)
            fl = 0.0;
        i0[a] = (size_t)fl;
        f[a] = x - fl;
    }
    size_t sx = vol->dim[0] > 1 ? 1 : 0;
    size_t sy = vol->dim[1] > 1 ? vol->dim[0] : 0;
    size_t sz = vol->dim[2] > 1 ? vol->dim[0] * vol->dim[1] : 0;
    const float *p = vol->data + i0[0] + vol->dim[0] * (i0[1] + vol->dim[1] * i0[2]);
    double c00 = p[0] + f[0] * (p[sx] - p[0]);
    double c10 = p[sy] + f[0] * (p[sy + sx] - p[sy]);
    double c01 = p[sz] + f[0] * (p[sz + sx] - p[sz]);
    double c11 = p[sz + sy] + f[0] * (p[sz + sy + sx] - p[sz + sy]);
    double c0 = c00 + f[1] * (c10 - c00);
    double c1 = c01 + f[1] * (c11 - c01);
    return (float)(c0 + f[2] * (c1 - c0));
}

float tt_volume_sample_lps(const tt_volume *vol, const double lps[3], float outside)
{
    double ijk[3];
    if (!tt_volume_lps_to_index(vol, lps, ijk))
        return outside;
    return tt_volume_sample(vol, ijk, outside);
}

/* ---- meta ---------------------------------------------------------------- */

tt_status tt_volume_meta_create(tt_context *ctx, tt_volume_meta **out)
{
    tt_volume_meta *m = tt_calloc(ctx, 1, sizeof *m);
    if (!m)
        return tt_error(ctx, TT_ERR_NOMEM, "volume meta: out of memory");
    m->rescale_slope = 1.0;
    m->ctx_ = ctx;
    *out = m;
    return TT_OK;
}

static char *dup_string(tt_context *ctx, const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = tt_alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

tt_status tt_volume_meta_copy(tt_context *ctx, const tt_volume_meta *src, tt_volume_meta **out)
{
    tt_volume_meta *m = tt_alloc(ctx, sizeof *m);
    if (!m)
        return tt_error(ctx, TT_ERR_NOMEM, "volume meta: out of memory");
    *m = *src;
    m->ctx_ = ctx;
    m->sop_instance_uids = NULL;
    m->source_path = dup_string(ctx, src->source_path);
    m->notes = dup_string(ctx, src->notes);
    if (src->instance_count) {
        m->sop_instance_uids = tt_calloc(ctx, src->instance_count, TT_UID_SIZE);
        if (m->sop_instance_uids)
            memcpy(m->sop_instance_uids, src->sop_instance_uids,
                   src->instance_count * TT_UID_SIZE);
    }
    if ((src->source_path && !m->source_path) || (src->notes && !m->notes) ||
        (src->instance_count && !m->sop_instance_uids)) {
        tt_volume_meta_free(m);
        return tt_error(ctx, TT_ERR_NOMEM, "volume meta: out of memory");
    }
    *out = m;
    return TT_OK;
}

tt_status tt_volume_meta_note(tt_volume_meta *meta, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    size_t old = meta->notes ? strlen(meta->notes) : 0;
    size_t add = strlen(buf);
    char *n = tt_realloc(meta->ctx_, meta->notes, old + add + 3);
    if (!n)
        return tt_error(meta->ctx_, TT_ERR_NOMEM, "volume meta: out of memory");
    if (old) {
        memcpy(n + old, "; ", 2);
        old += 2;
    }
    memcpy(n + old, buf, add + 1);
    meta->notes = n;
    return TT_OK;
}

void tt_volume_meta_free(tt_volume_meta *meta)
{
    if (!meta)
        return;
    tt_context *ctx = meta->ctx_;
    tt_free(ctx, meta->sop_instance_uids);
    tt_free(ctx, meta->source_path);
    tt_free(ctx, meta->notes);
    tt_free(ctx, meta);
}
