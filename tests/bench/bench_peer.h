/* Shared by the peer benchmarks (peer_*.c, bench_tree.c, bench_distance.c):
 * a clock, error exit, and writing a peer's triangles as a PLY in LPS mm. */
#ifndef TT_BENCH_PEER_H
#define TT_BENCH_PEER_H

#define _POSIX_C_SOURCE 200809L
#include "tubetree/mesher.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "peer_vtk.h"

static inline double peer_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline int peer_fail(const char *prog, tt_context *ctx)
{
    fprintf(stderr, "%s: %s\n", prog, tt_context_message(ctx));
    return 2;
}

/* Copies the triangles into a tt_mesh and writes it (binary PLY, SPACE=LPS).
 * m (3x3, row-major) and o map the adapter's coordinates to LPS: p' = m p + o
 * (m NULL = identity). */
static inline tt_status peer_write(tt_context *ctx, const peer_tris *t, const double *m,
                                   const double o[3], const char *path, const char *comment)
{
    tt_mesh mesh;
    tt_mesh_init(&mesh);
    tt_status st = tt_mesh_reserve(ctx, &mesh, t->npoints, t->ntris, 3, 0, 0);
    if (st)
        return st;
    for (size_t i = 0; i < t->npoints; i++) {
        const double *p = t->points + 3 * i;
        double *q = mesh.points + 3 * i;
        for (int r = 0; r < 3; r++)
            q[r] = (m ? m[3 * r] * p[0] + m[3 * r + 1] * p[1] + m[3 * r + 2] * p[2] : p[r]) +
                   (o ? o[r] : 0);
    }
    memcpy(mesh.faces, t->tris, 3 * sizeof(uint32_t) * t->ntris);
    mesh.point_count = t->npoints;
    mesh.face_count = t->ntris;
    tt_write_options wo = {0, 1, "LPS", comment};
    st = tt_mesh_write(ctx, &mesh, path, &wo);
    tt_mesh_free(&mesh);
    return st;
}

#endif
