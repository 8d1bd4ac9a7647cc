/* Speed of the exact self-intersection check (selfint.c) on a mesh file.
 *
 * Reads MESH.{ply,obj} (tt_mesh_read, mesher floor only), runs the whole-mesh
 * check (tt_mesh_self_intersection_pairs_) once and prints the CPU
 * seconds, microseconds per triangle and the pair count; with a second
 * argument also the same mesh as separate triangles (each quad split along
 * its shorter diagonal, vertices shared by index: what a welded STL gives).
 *
 * usage: bench_selfint MESH.{ply,obj} [triangles] */
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

static double cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static int run(tt_context *ctx, const tt_mesh *m, const char *what)
{
    size_t tris = m->face_count * (m->face_size == 4 ? 2 : 1), n = 0, best_n = 0;
    double best = 1e300;
    for (int rep = 0; rep < 1; rep++) {
        uint32_t pair[2 * 16];
        double t0 = cpu();
        if (tt_mesh_self_intersection_pairs_(ctx, m, &n, pair, 16)) {
            fprintf(stderr, "bench_selfint: %s\n", tt_context_message(ctx));
            return 1;
        }
        double t = cpu() - t0;
        if (t < best)
            best = t, best_n = n;
    }
    printf("%-10s faces %9zu triangles %9zu pairs %7zu  %.3f s CPU  %.2f us/triangle\n", what,
           m->face_count, tris, best_n, best, 1e6 * best / (double)(tris ? tris : 1));
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_selfint MESH.{ply,obj} [triangles]\n");
        return 1;
    }
    setvbuf(stdout, NULL, _IOLBF, 0);
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, t;
    tt_mesh_init(&m);
    tt_mesh_init(&t);
    int rc = 1;
    if (tt_mesh_read(ctx, argv[1], &m)) {
        fprintf(stderr, "bench_selfint: %s\n", tt_context_message(ctx));
        goto out;
    }
    if (run(ctx, &m, "faces"))
        goto out;
    if (argc > 2 && m.face_size == 4) {
        if (tt_mesh_triangulate(ctx, &m, &t)) {
            fprintf(stderr, "bench_selfint: %s\n", tt_context_message(ctx));
            goto out;
        }
        if (run(ctx, &t, "triangles"))
            goto out;
    }
    rc = 0;
out:
    tt_mesh_free(&m);
    tt_mesh_free(&t);
    tt_context_destroy(ctx);
    return rc;
}
