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
        return tt_error(ctx, TT_ERR_USAGE, "stl.c: %s: STL needs triangles", path);
    if (mesh->face_count > UINT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "stl.c: %s: %zu triangles exceed STL's 32-bit count",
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
        return tt_error(ctx, TT_ERR_IO, "stl.c: %s: write failed (disk full?)", path);
    }
    return tt_output_commit(&o);
}
