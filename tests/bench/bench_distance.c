/* bench_distance: how far a mesh's vertices lie from the ideal surface of a
 * tree (the union of round cones, tt_ideal), relative to the local radius
 * (the radius of the closest round cone).
 *   bench_distance MESH.{ply,obj,vtp,vtk,stl} TREE.swc
 * Prints vertices, faces, mean and p95 and max of |d|/r, and the mean of
 * the signed d/r (+ = outside, too thick). */
#include "bench_peer.h"
#include "tubetree/modules.h"

#include <math.h>

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_distance MESH TREE.swc\n");
        return 1;
    }
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tree *t;
    tt_ideal *id;
    if (!ctx || tt_import_mesh(ctx, argv[1], &m, NULL) || tt_swc_read(ctx, argv[2], &t) ||
        tt_ideal_create(ctx, t, &id))
        return peer_fail("bench_distance", ctx);
    size_t n = m.point_count;
    double *rel = malloc((n ? n : 1) * sizeof *rel), sum = 0, sum_signed = 0;
    if (!rel)
        return 2;
    for (size_t i = 0; i < n; i++) {
        tt_ideal_info info;
        double d = tt_ideal_distance(id, m.points + 3 * i, &info) / info.radius;
        rel[i] = fabs(d);
        sum += rel[i], sum_signed += d;
    }
    qsort(rel, n, sizeof *rel, cmp_d);
    printf("vertices=%zu faces=%zu mean=%.5f p95=%.5f max=%.5f signed_mean=%.5f\n", n,
           m.face_count, n ? sum / (double)n : 0, n ? rel[(size_t)(0.95 * (double)(n - 1))] : 0,
           n ? rel[n - 1] : 0, n ? sum_signed / (double)n : 0);
    free(rel);
    tt_ideal_destroy(id);
    tt_tree_destroy(t);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
