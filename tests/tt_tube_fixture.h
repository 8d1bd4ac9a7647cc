/* One hand-made tube mesh for the tests and benchmarks that need a surface
 * without going through the tiler: `rings` circles of `around` points, each
 * in a plane z = const, joined by quads counter-clockwise seen from outside
 * (A_k, A_k+1, B_k+1, B_k), ends open.  The caller says where each ring is. */
#ifndef TT_TUBE_FIXTURE_H
#define TT_TUBE_FIXTURE_H

#include "tubetree/mesher.h"

#include <math.h>
#include <stddef.h>

typedef struct tt_tube_fixture {
    unsigned around, rings; /* around >= 3, rings >= 2 */
    /* Ring i (0 .. rings-1): centre (mm) and radius (mm). */
    void (*ring)(void *user, unsigned i, double centre[3], double *radius);
    void *user;
    int normals;       /* also write the outward unit normals (cos t, sin t, 0) */
    int face_segments; /* also fill face_segment[f] = f (provenance tests) */
} tt_tube_fixture;

static inline tt_status tt_tube_fixture_build(tt_context *ctx, const tt_tube_fixture *t,
                                              tt_mesh *m)
{
    const size_t n = t->around, np = n * t->rings, nf = n * (t->rings - 1);
    tt_mesh_init(m);
    tt_status st = tt_mesh_reserve(ctx, m, np, nf, 4, t->normals, t->face_segments);
    if (st)
        return st;
    for (unsigned i = 0; i < t->rings; i++) {
        double c[3], r;
        t->ring(t->user, i, c, &r);
        for (size_t k = 0; k < n; k++) {
            double a = 6.283185307179586 * (double)k / (double)n;
            size_t v = i * n + k;
            m->points[3 * v] = c[0] + r * cos(a);
            m->points[3 * v + 1] = c[1] + r * sin(a);
            m->points[3 * v + 2] = c[2];
            if (t->normals) {
                m->normals[3 * v] = (float)cos(a);
                m->normals[3 * v + 1] = (float)sin(a);
                m->normals[3 * v + 2] = 0.f;
            }
        }
    }
    for (size_t i = 0; i + 1 < t->rings; i++)
        for (size_t k = 0; k < n; k++) {
            size_t f = i * n + k;
            uint32_t *q = m->faces + 4 * f;
            q[0] = (uint32_t)(i * n + k);
            q[1] = (uint32_t)(i * n + (k + 1) % n);
            q[2] = (uint32_t)((i + 1) * n + (k + 1) % n);
            q[3] = (uint32_t)((i + 1) * n + k);
            if (t->face_segments)
                m->face_segment[f] = (int32_t)f;
        }
    m->point_count = np;
    m->face_count = nf;
    return TT_OK;
}

#endif
