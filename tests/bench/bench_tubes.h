/* Shared by the osd benchmarks: a base mesh of `tubes` bent 4-ring tubes of
 * `rings` squares each (4·(rings−1) quads per tube), laid out on a grid,
 * and the matching tree (one root segment per tube) for the fit. */
#ifndef TT_BENCH_TUBES_H
#define TT_BENCH_TUBES_H

#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

static double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double bench_peak_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0; /* Linux: KiB */
}

static void tube_centre(size_t t, size_t i, int side, double r, double c[3])
{
    double x0 = (double)(t % (size_t)side) * 8 * r, y0 = (double)(t / (size_t)side) * 8 * r;
    double s = (double)i * r;
    c[0] = x0 + r * sin(0.05 * s), c[1] = y0 + r * cos(0.03 * s) - r, c[2] = s;
}

/* Frames are the plain xy plane (the tubes bend gently). */
static int bench_tubes(tt_context *ctx, size_t tubes, size_t rings, double r, double scale,
                       tt_mesh *m, tt_tree **tree)
{
    int side = (int)ceil(sqrt((double)tubes));
    size_t nq = tubes * 4 * (rings - 1);
    if (tt_mesh_reserve(ctx, m, tubes * 4 * rings, nq, 4, 0, 1))
        return 1;
    size_t f = 0;
    for (size_t t = 0; t < tubes; t++) {
        uint32_t b = (uint32_t)(t * 4 * rings);
        for (size_t i = 0; i < rings; i++) {
            double c[3];
            tube_centre(t, i, side, r, c);
            for (int k = 0; k < 4; k++) {
                double a = k * 1.57079632679489661923;
                double *p = &m->points[3 * (b + 4 * i + (size_t)k)];
                p[0] = c[0] + scale * r * cos(a), p[1] = c[1] + scale * r * sin(a), p[2] = c[2];
            }
        }
        for (size_t i = 0; i + 1 < rings; i++)
            for (uint32_t k = 0; k < 4; k++, f++) {
                uint32_t *q = &m->faces[4 * f], a = b + 4 * (uint32_t)i;
                q[0] = a + k, q[1] = a + (k + 1) % 4, q[2] = a + 4 + (k + 1) % 4, q[3] = a + 4 + k;
                m->face_segment[f] = (int32_t)t;
            }
    }
    m->point_count = tubes * 4 * rings;
    m->face_count = nq;
    if (!tree)
        return 0;
    if (tt_tree_create(ctx, tree))
        return 1;
    tt_section *s = malloc(rings * sizeof *s);
    for (size_t t = 0; t < tubes; t++) {
        for (size_t i = 0; i < rings; i++) {
            tube_centre(t, i, side, r, s[i].c);
            s[i].r = r;
        }
        if (tt_tree_add_segment(ctx, *tree, -1, rings, s, NULL)) {
            free(s);
            return 1;
        }
    }
    free(s);
    return 0;
}

#endif
