/* Benchmark: writing the level-2 mesh of 10^5 base quads (1.6 M quads) as
 * binary STL (target <= 0.3 s), VTP, PLY and GLB through tt_export_mesh.
 *   bench_export [dir=/tmp] [base_quads=100000]
 * Prints figures only; files are removed afterwards. */
#include "bench_tubes.h"

#include <malloc.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "/tmp";
    /* keep freed memory: later formats reuse warm pages (first touch of
     * fresh memory is slow on virtual machines; see bench_subdivide) */
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
    size_t quads = argc > 2 ? strtoull(argv[2], NULL, 10) : 100000;
    size_t tubes = 100, rings = quads / (4 * tubes) + 1;
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.fit = TT_FIT_NONE;
    if (bench_tubes(ctx, tubes, rings, 1.0, tt_ring_scale_for_limit(), &base, NULL) ||
        tt_subdivide(ctx, &base, NULL, &opt, &out, NULL)) {
        fprintf(stderr, "bench_export: %s\n", tt_context_message(ctx));
        return 1;
    }
    printf("bench_export: level-2 mesh of %zu base quads: %zu quads, %zu points\n", base.face_count,
           out.face_count, out.point_count);
    const char *ext[] = {"stl", "vtp", "ply", "glb", "vtk", "obj"};
    for (int i = 0; i < 12; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/bench_export_%d.%s", dir, (int)getpid(), ext[i % 6]);
        double t0 = bench_now();
        if (tt_export_mesh(ctx, &out, path, NULL)) {
            fprintf(stderr, "bench_export: %s\n", tt_context_message(ctx));
            return 1;
        }
        double t1 = bench_now();
        FILE *f = fopen(path, "rb");
        long size = 0;
        if (f) {
            fseek(f, 0, SEEK_END);
            size = ftell(f);
            fclose(f);
        }
        printf("  %-4s %.3f s  %.1f MB%s\n", ext[i % 6], t1 - t0, (double)size / 1048576.0,
               i < 6 ? " (first round)" : "");
        remove(path);
    }
    printf("  peak RSS %.0f MB\n", bench_peak_mb());
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}
