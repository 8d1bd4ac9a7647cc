/* bench_write: writing a level-2-sized mesh (1.6 M quads, a synthetic open
 * tube of 64 x 25000 quads) as binary PLY, ascii PLY and OBJ, with and
 * without normals.  Prints the median of 5 runs: wall seconds, MB/s, and the
 * CPU seconds of the process (on a loaded machine wall time is mostly waiting).
 *   bench_write [DIR] [QUADS]      (DIR default /tmp, QUADS default 1600000)
 * Target: binary PLY of 1.6 M quads in <= 0.3 s. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/mesher.h"
#include "../tt_tube_fixture.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define AROUND 64u
#define RUNS 5

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* An open tube along a gently curved axis: rings x AROUND quads. */
static void write_ring(void *user, unsigned i, double c[3], double *r)
{
    double t = (double)i / *(const unsigned *)user;
    c[0] = 30 * sin(3 * t) - 80, c[1] = 20 * cos(2 * t) + 15, c[2] = 400 * t - 200;
    *r = 3 + 2 * sin(40 * t);
}

static tt_status make_tube(tt_context *ctx, tt_mesh *m, unsigned rings)
{
    tt_tube_fixture t = {AROUND, rings + 1, write_ring, &rings, 1, 0};
    return tt_tube_fixture_build(ctx, &t, m);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "/tmp";
    size_t quads = argc > 2 ? strtoull(argv[2], NULL, 10) : 1600000;
    unsigned rings = (unsigned)((quads + AROUND - 1) / AROUND);
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh mesh;
    if (!ctx || make_tube(ctx, &mesh, rings)) {
        fprintf(stderr, "bench_write: %s\n", ctx ? tt_context_message(ctx) : "out of memory");
        return 1;
    }
    float *normals = mesh.normals;
    printf("mesh: %zu points, %zu quads (open tube %u x %u)\n", mesh.point_count, mesh.face_count,
           AROUND, rings);
    printf("%-12s %-8s %8s %10s %8s %8s\n", "format", "normals", "MB", "median_s", "MB/s", "cpu_s");
    static const struct {
        const char *name, *ext;
        int ascii, normals;
    } cases[] = {
        {"ply-binary", "ply", 0, 0}, {"ply-binary", "ply", 0, 1}, {"ply-ascii", "ply", 1, 0},
        {"obj", "obj", 0, 0},        {"obj", "obj", 0, 1},
    };
    int rc = 0;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/bench_write.%s", dir, cases[c].ext);
        mesh.normals = cases[c].normals ? normals : NULL;
        tt_write_options opt = {0};
        opt.ascii = cases[c].ascii;
        double t[RUNS], cpu[RUNS];
        for (int r = 0; r < RUNS; r++) {
            double t0 = now();
            clock_t c0 = clock();
            if (tt_mesh_write(ctx, &mesh, path, &opt)) {
                fprintf(stderr, "bench_write: %s\n", tt_context_message(ctx));
                rc = 1;
                break;
            }
            t[r] = now() - t0;
            cpu[r] = (double)(clock() - c0) / CLOCKS_PER_SEC;
        }
        if (rc)
            break;
        struct stat sb;
        double mb = stat(path, &sb) == 0 ? sb.st_size / 1e6 : 0;
        remove(path);
        qsort(t, RUNS, sizeof t[0], cmp_double);
        qsort(cpu, RUNS, sizeof cpu[0], cmp_double);
        printf("%-12s %-8s %8.1f %10.3f %8.0f %8.3f\n", cases[c].name, cases[c].normals ? "yes" : "no",
               mb, t[RUNS / 2], mb / t[RUNS / 2], cpu[RUNS / 2]);
    }
    mesh.normals = normals;
    tt_mesh_free(&mesh);
    tt_context_destroy(ctx);
    return rc;
}
