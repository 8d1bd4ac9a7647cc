/* Benchmark: Catmull–Clark level-2 subdivision of a base mesh of 10^6 quads
 * (target <= 1.5 s single-threaded), peak memory.  Prints figures only.
 *   bench_subdivide [base_quads=1000000] [level=2] [limit=0] [fit=none|ideal] [runs=2]
 * The base: 1000 bent 4-ring tubes (hand-made, the tiler's output shape).
 * Run 1 is "cold": every page it touches is new to the process, and on a
 * virtual machine first touch can cost ~3 ms per MB (measure it: the
 * "first touch" line).  Later runs reuse the freed heap (mmap disabled,
 * no trimming), so they show the compute time. */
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

int main(int argc, char **argv)
{
    size_t quads = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000;
    int level = argc > 2 ? atoi(argv[2]) : 2;
    int limit = argc > 3 ? atoi(argv[3]) : 0;
    int fit = argc > 4 && strcmp(argv[4], "ideal") == 0;
    int runs = argc > 5 ? atoi(argv[5]) : 2;
    printf("bench_subdivide: first touch of fresh memory %.2f ms/MB on this machine\n",
           first_touch_ms_per_mb());
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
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
    double t0 = 0, t1 = 0;
    for (int run = 0; run < runs; run++) {
        if (run > 0)
            tt_mesh_free(&out);
        t0 = bench_now();
        if (tt_subdivide(ctx, &base, tree, &opt, &out, &st)) {
            fprintf(stderr, "bench_subdivide: %s\n", tt_context_message(ctx));
            return 1;
        }
        t1 = bench_now();
        printf("  run %d (%s): %.3f s\n", run + 1, run ? "warm heap" : "cold", t1 - t0);
    }
    printf("bench_subdivide: base %zu quads (%zu tubes x %zu rings) -> level %d: %zu quads, %zu points\n",
           base.face_count, tubes, rings, level, out.face_count, out.point_count);
    printf("  last run, limit %d, fit %s: total %.3f s (refine+normals %.3f s, fit %.3f s), single thread\n",
           limit, fit ? "ideal" : "none", t1 - t0, st.seconds_refine, st.seconds_fit);
    printf("  peak RSS %.0f MB (base mesh %.0f MB before; output mesh %.0f MB)\n", bench_peak_mb(),
           mem0, (double)(out.point_count * (24 + 12) + out.face_count * (16 + 4)) / 1048576.0);
    if (fit)
        printf("  fit: tube p95 %.4f %% -> %.4f %%, moved %zu vertices\n",
               100 * st.before_fit.tube_p95, 100 * st.after_fit.tube_p95, st.moved_vertices);
    tt_tree_destroy(tree);
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}
