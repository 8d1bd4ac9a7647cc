/* Area-weighted unit vertex normals of a quad or triangle mesh
 * (tubetree/fit.h: the fit moves along them). */
#include "tubetree/fit.h"

#include <math.h>
#include <string.h>

/* Area-weighted face normals summed into acc (float: at most a few faces
 * meet at a vertex, so float sums lose nothing that matters for a normal,
 * and the accumulator can be the output array itself).  Quads use the cross
 * of the diagonals (2 × vector area), triangles the cross of two edges; one
 * loop per face size so the corner loop is unrolled (it runs once per face
 * of a 16 M-quad level-2 mesh). */
static void add_normal(float *acc, uint32_t v, const float n[3])
{
    float *o = &acc[3 * (size_t)v];
    o[0] += n[0], o[1] += n[1], o[2] += n[2];
}

static void cross_to_float(const double e[3], const double g[3], float n[3])
{
    n[0] = (float)(e[1] * g[2] - e[2] * g[1]);
    n[1] = (float)(e[2] * g[0] - e[0] * g[2]);
    n[2] = (float)(e[0] * g[1] - e[1] * g[0]);
}

static void accumulate_face_normals(const tt_mesh *m, float *acc)
{
    const double *p = m->points;
    const uint32_t *q = m->faces;
    memset(acc, 0, 3 * m->point_count * sizeof *acc);
    if (m->face_size == 4) {
        for (size_t f = 0; f < m->face_count; f++, q += 4) {
            const double *a = &p[3 * (size_t)q[0]], *b = &p[3 * (size_t)q[1]];
            const double *c = &p[3 * (size_t)q[2]], *d = &p[3 * (size_t)q[3]];
            double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double g[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
            float n[3];
            cross_to_float(e, g, n);
            for (int k = 0; k < 4; k++)
                add_normal(acc, q[k], n);
        }
    } else {
        for (size_t f = 0; f < m->face_count; f++, q += 3) {
            const double *a = &p[3 * (size_t)q[0]], *b = &p[3 * (size_t)q[1]];
            const double *c = &p[3 * (size_t)q[2]];
            double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double g[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            float n[3];
            cross_to_float(e, g, n);
            for (int k = 0; k < 3; k++)
                add_normal(acc, q[k], n);
        }
    }
}

static void normalize_all(float *n, size_t count)
{
    for (size_t i = 0; i < count; i++, n += 3) {
        double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        double s = len > 0 ? 1.0 / len : 0.0;
        for (int j = 0; j < 3; j++)
            n[j] = (float)(n[j] * s);
    }
}

tt_status tt_mesh_compute_normals(tt_context *ctx, tt_mesh *m)
{
    if (!m->normals) {
        tt_status st = tt_mesh_reserve(ctx, m, m->point_count, m->face_count, m->face_size, 1,
                                       m->face_segment != NULL);
        if (st)
            return st;
    }
    accumulate_face_normals(m, m->normals);
    normalize_all(m->normals, m->point_count);
    return TT_OK;
}
