/* Binary STL: 80-byte header, uint32 triangle count, then per triangle
 * 12 float32 (normal, 3 vertices) and a uint16 attribute count. */
#include "stl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static unsigned char *put_f32(unsigned char *b, double v)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, 4);
    b[0] = (unsigned char)u, b[1] = (unsigned char)(u >> 8), b[2] = (unsigned char)(u >> 16),
    b[3] = (unsigned char)(u >> 24);
    return b + 4;
}

tt_status tt_stl_write(tt_context *ctx, const tt_mesh *mesh, const char *path, const char *header)
{
    if (mesh->face_size != 3)
        return tt_error(ctx, TT_ERR_USAGE, "%s: STL needs triangles", path);
    if (mesh->face_count > UINT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu triangles exceed STL's 32-bit count",
                        path, mesh->face_count);
    tt_output o;
    tt_status st = tt_output_open(ctx, path, &o);
    if (st)
        return st;
    FILE *f = o.file;
    unsigned char head[84];
    memset(head, ' ', 80);
    if (header)
        memcpy(head, header, strlen(header) < 80 ? strlen(header) : 80);
    uint32_t n = (uint32_t)mesh->face_count;
    head[80] = (unsigned char)n, head[81] = (unsigned char)(n >> 8), head[82] = (unsigned char)(n >> 16),
    head[83] = (unsigned char)(n >> 24);
    int ok = fwrite(head, 1, 84, f) == 84;
    enum { CHUNK = 4096 };
    static const size_t rec = 50;
    unsigned char buf[CHUNK * 50];
    const double *p = mesh->points;
    for (size_t t0 = 0; ok && t0 < mesh->face_count; t0 += CHUNK) {
        size_t cnt = mesh->face_count - t0 < CHUNK ? mesh->face_count - t0 : CHUNK;
        for (size_t k = 0; k < cnt; k++) {
            const uint32_t *tri = &mesh->faces[3 * (t0 + k)];
            const double *a = &p[3 * tri[0]], *b = &p[3 * tri[1]], *c = &p[3 * tri[2]];
            double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double g[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double nrm[3] = {e[1] * g[2] - e[2] * g[1], e[2] * g[0] - e[0] * g[2],
                             e[0] * g[1] - e[1] * g[0]};
            double len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            double s = len > 0 ? 1.0 / len : 0.0;
            unsigned char *w = buf + rec * k;
            for (int j = 0; j < 3; j++)
                w = put_f32(w, nrm[j] * s);
            for (int v = 0; v < 3; v++)
                for (int j = 0; j < 3; j++)
                    w = put_f32(w, p[3 * tri[v] + j]);
            w[0] = w[1] = 0;
        }
        ok = fwrite(buf, rec, cnt, f) == cnt;
    }
    if (!ok) {
        tt_output_abort(&o);
        return tt_error(ctx, TT_ERR_IO, "%s: write failed (disk full?)", path);
    }
    return tt_output_commit(&o);
}

/* The points of identical coordinates (==, so -0 is 0) merged into the first
 * of them, numbered in order of first appearance, and the triangles that
 * then repeat a point dropped: what vtkSTLReader's merging gives, by a hash
 * of the coordinates instead of its fixed 50^3-bucket locator (which scans
 * thousands of points per bucket on a sparse vessel tree: ~50 s for 1.8 M
 * triangles). */
static uint64_t coord_bits(double x)
{
    uint64_t u;
    x += 0.0; /* -0 -> +0 */
    memcpy(&u, &x, sizeof u);
    return u;
}

tt_status tt_stl_weld(tt_context *ctx, tt_mesh *m)
{
    size_t np = m->point_count;
    if (m->face_size != 3 || np == 0)
        return TT_OK;
    int bits = 4;
    while (((size_t)1 << bits) < 2 * np)
        bits++;
    size_t cap = (size_t)1 << bits;
    uint32_t *slot = tt_alloc(ctx, cap * sizeof *slot), *map = tt_alloc(ctx, np * sizeof *map);
    if (!slot || !map) {
        tt_free(ctx, slot);
        tt_free(ctx, map);
        return tt_error(ctx, TT_ERR_NOMEM, "stl: out of memory merging %zu points", np);
    }
    memset(slot, 0xff, cap * sizeof *slot);
    size_t n = 0;
    for (size_t i = 0; i < np; i++) {
        const double *p = m->points + 3 * i;
        uint64_t h = coord_bits(p[0]) * UINT64_C(0x9E3779B97F4A7C15);
        h = (h ^ coord_bits(p[1])) * UINT64_C(0xC2B2AE3D27D4EB4F);
        h = (h ^ coord_bits(p[2])) * UINT64_C(0x165667B19E3779F9);
        size_t s = (size_t)(h >> (64 - bits));
        for (;; s = (s + 1) & (cap - 1)) {
            if (slot[s] == UINT32_MAX) {
                memmove(m->points + 3 * n, p, 3 * sizeof *p);
                if (m->normals)
                    memmove(m->normals + 3 * n, m->normals + 3 * i, 3 * sizeof *m->normals);
                slot[s] = (uint32_t)n;
                map[i] = (uint32_t)n++;
                break;
            }
            const double *q = m->points + 3 * (size_t)slot[s];
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
                map[i] = slot[s];
                break;
            }
        }
    }
    size_t nf = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        uint32_t a = map[m->faces[3 * f]], b = map[m->faces[3 * f + 1]], c = map[m->faces[3 * f + 2]];
        if (a == b || a == c || b == c)
            continue;
        m->faces[3 * nf] = a;
        m->faces[3 * nf + 1] = b;
        m->faces[3 * nf + 2] = c;
        if (m->face_segment)
            m->face_segment[nf] = m->face_segment[f];
        nf++;
    }
    m->point_count = n;
    m->face_count = nf;
    tt_free(ctx, slot);
    tt_free(ctx, map);
    return TT_OK;
}
