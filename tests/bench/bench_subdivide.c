/* Benchmark: Catmull–Clark level-2 subdivision of a base mesh of 10^6 quads
 * (target <= 1.5 s single-threaded), peak memory.  Prints figures only.
 *   bench_subdivide [base_quads=1000000] [level=2] [limit=0] [fit=none|ideal]
 *                   [runs=3] [heap=keep|default]
 * The base: 1000 bent 4-ring tubes (hand-made, the tiler's output shape).
 * Each run prints wall time, CPU time (user+sys of this process) and the
 * minor page faults it took.  Run 1 is "cold": every page it touches is new
 * to the process, and on a virtual machine the first touch of a page can
 * cost several ms per MB (the "first touch" line measures it; it varies
 * with the host).  With heap=keep (default) freed memory stays in the heap
 * (mmap disabled, no trimming), so later runs reuse warm pages and show the
 * compute time; heap=default keeps glibc's defaults, like the CLI, where
 * every large block is a fresh mmap and every run is cold.
 * The machine is shared: quote the median of the warm runs, CPU time
 * beside wall time, and the load average printed at start and end. */
#include "bench_tubes.h"

#include <malloc.h>
#include <string.h>

static char *volatile sink;

static double first_touch_ms_per_mb(void)
{
    size_t n = 64u << 20;
    double t0 = bench_now();
    char *p = malloc(n);
    if (!p)
        return 0;
    memset(p, 1, n);
    double t = bench_now() - t0;
    sink = p;
    free(sink);
    return 1000.0 * t / 64.0;
}

static double cpu_seconds(long *minor_faults)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    *minor_faults = ru.ru_minflt;
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

static void print_load(const char *when)
{
    double la[3] = {0, 0, 0};
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf %lf %lf", &la[0], &la[1], &la[2]) != 3)
            la[0] = la[1] = la[2] = 0;
        fclose(f);
    }
    printf("  load average at %s: %.2f %.2f %.2f\n", when, la[0], la[1], la[2]);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv)
{
    size_t quads = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
    int level = argc > 2 ? atoi(argv[2]) : 2;
    int limit = argc > 3 ? atoi(argv[3]) : 0;
    int fit = argc > 4 && strcmp(argv[4], "ideal") == 0;
    int runs = argc > 5 ? atoi(argv[5]) : 3;
    int keep_heap = !(argc > 6 && strcmp(argv[6], "default") == 0);
    if (runs < 1 || runs > 64)
        runs = 3;
    print_load("start");
    printf("bench_subdivide: first touch of fresh memory %.2f ms/MB on this machine\n",
           first_touch_ms_per_mb());
    if (keep_heap) {
        mallopt(M_MMAP_MAX, 0);
        mallopt(M_TRIM_THRESHOLD, -1);
    }
    size_t tubes = quads >= 4000 ? 1000 : 1, rings = quads / (4 * tubes) + 1;
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    tt_tree *tree = NULL;
    if (bench_tubes(ctx, tubes, rings, 1.0, tt_ring_scale_for_limit(), &base, fit ? &tree : NULL)) {
        fprintf(stderr, "bench_subdivide: %s\n", tt_context_message(ctx));
        return 1;
    }
    double mem0 = bench_peak_mb();
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.level = level;
    opt.limit = limit;
    opt.fit = fit ? TT_FIT_IDEAL : TT_FIT_NONE;
    tt_subdivide_stats st;
    double wall[64], cpu[64];
    for (int run = 0; run < runs; run++) {
        if (run > 0)
            tt_mesh_free(&out);
        long f0, f1;
        double c0 = cpu_seconds(&f0), t0 = bench_now();
        if (tt_subdivide(ctx, &base, tree, &opt, &out, &st)) {
            fprintf(stderr, "bench_subdivide: %s\n", tt_context_message(ctx));
            return 1;
        }
        wall[run] = bench_now() - t0;
        cpu[run] = cpu_seconds(&f1) - c0;
        printf("  run %d (%s): %.3f s wall, %.3f s CPU, %ld minor faults (%.0f MB)\n", run + 1,
               run && keep_heap ? "warm heap" : "cold", wall[run], cpu[run], f1 - f0,
               (double)(f1 - f0) * 4096.0 / 1048576.0);
    }
    printf("bench_subdivide: base %zu quads (%zu tubes x %zu rings) -> level %d: %zu quads, %zu points\n",
           base.face_count, tubes, rings, level, out.face_count, out.point_count);
    printf("  limit %d, fit %s, heap %s, single thread; last run: refine+normals %.3f s, fit %.3f s\n",
           limit, fit ? "ideal" : "none", keep_heap ? "keep" : "default", st.seconds_refine,
           st.seconds_fit);
    if (runs > 1 && keep_heap) {
        double cold_wall = wall[0], cold_cpu = cpu[0];
        printf("  cold: %.3f s wall, %.3f s CPU; warm median of %d: %.3f s wall, %.3f s CPU\n",
               cold_wall, cold_cpu, runs - 1, median(wall + 1, runs - 1), median(cpu + 1, runs - 1));
    } else {
        printf("  median of %d: %.3f s wall, %.3f s CPU\n", runs, median(wall, runs), median(cpu, runs));
    }
    printf("  peak RSS %.0f MB (base mesh %.0f MB before; output mesh %.0f MB)\n", bench_peak_mb(),
           mem0,
           (double)(out.point_count * (24 + (out.normals ? 12 : 0)) +
                    out.face_count * (16 + (out.face_segment ? 4 : 0))) / 1048576.0);
    if (fit)
        printf("  fit: tube p95 %.4f %% -> %.4f %%, moved %zu vertices\n",
               100 * st.before_fit.tube_p95, 100 * st.after_fit.tube_p95, st.moved_vertices);
    print_load("end");
    tt_tree_destroy(tree);
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}
