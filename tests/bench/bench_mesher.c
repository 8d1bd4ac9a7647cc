/* bench_mesher: tt_tile on seeded random trees of 10^2 .. 10^7 slabs.
 * Prints ns per slab: "cold" = the first run into a fresh mesh (allocation
 * and page faults included), "wall" = median wall time (tt_tile's stats) of
 * the following runs, which reuse the mesh's buffers, and "cpu" = median
 * process CPU time of those runs (clock(); less disturbed by other load on
 * a shared machine; split into user and sys = page faults of fresh
 * scratch memory), quads, and peak memory in bytes per slab: the
 * tree's own arrays plus the peak of everything tt_tile allocates (output
 * mesh included), counted through a custom tt_allocator.
 * Targets (single thread): <= 50 ns/slab, ns/slab at 10^7 within 1.5x of
 * 10^4, <= 400 bytes/slab.
 * Trees are generated depth-first (stored like an SWC file written
 * depth-first: a joint's children next to it) and breadth-first (a joint's
 * children far from it in memory: cache misses at every joint).
 * Usage: bench_mesher [max_slabs (default 1e7)] [seed] [dfs|bfs|both] */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/mesher.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

typedef struct counter {
    size_t cur, peak;
} counter;

/* each block carries its size in a 16-byte header */
static void *c_alloc(void *u, size_t n)
{
    counter *c = u;
    size_t *p = malloc(n + 16);
    if (!p)
        return NULL;
    p[0] = n;
    c->cur += n;
    if (c->cur > c->peak)
        c->peak = c->cur;
    return (char *)p + 16;
}
static void c_free(void *u, void *q)
{
    if (!q)
        return;
    counter *c = u;
    size_t *p = (size_t *)((char *)q - 16);
    c->cur -= p[0];
    free(p);
}
static void *c_realloc(void *u, void *q, size_t n)
{
    if (!q)
        return c_alloc(u, n);
    counter *c = u;
    size_t *p = (size_t *)((char *)q - 16);
    size_t old = p[0];
    size_t *np = realloc(p, n + 16);
    if (!np)
        return NULL;
    np[0] = n;
    c->cur = c->cur - old + n;
    if (c->cur > c->peak)
        c->peak = c->cur;
    return (char *)np + 16;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    double maxs = argc > 1 ? atof(argv[1]) : 1e7;
    uint64_t seed = argc > 2 ? strtoull(argv[2], NULL, 10) : 20261214;
    const char *which = argc > 3 ? argv[3] : "both";
    counter cnt = {0, 0};
    tt_allocator a = {c_alloc, c_realloc, c_free, &cnt};
    tt_context *ctx = tt_context_create(&a);
    if (!ctx)
        return 1;
    printf("# bench_mesher: tt_tile on random trees (seed %llu, default tt_random_tree_options)\n",
           (unsigned long long)seed);
    printf("# %5s %10s %9s %10s %10s %5s %9s %9s %9s %8s %8s %9s %10s %10s\n", "order", "slabs",
           "segments", "quads", "visits", "runs", "cold ns", "wall ns", "cpu ns", "user ns", "sys ns", "Mslab/s",
           "bytes/slab", "tree B/sl");
    for (int dfs = 1; dfs >= 0; dfs--) {
    if ((dfs && strcmp(which, "bfs") == 0) || (!dfs && strcmp(which, "dfs") == 0))
        continue;
    double ns4 = 0, ns7 = 0;
    for (double S = 100; S <= maxs * 1.0001; S *= 10) {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.seed = seed;
        ro.target_slabs = (size_t)S;
        ro.depth_first = dfs;
        tt_tree *t;
        if (tt_tree_random(ctx, &ro, &t)) {
            fprintf(stderr, "bench_mesher: %s\n", tt_context_message(ctx));
            return 1;
        }
        /* the tree's own arrays (without the generator's spare capacity) */
        size_t nseg = tt_tree_segment_count(t), nsec = tt_tree_section_count(t);
        double tree_bytes = (double)nsec * sizeof(tt_section) +
                            (double)nseg * (sizeof(tt_segment) + sizeof(int32_t));
        int runs = S <= 1e4 ? 51 : S <= 1e5 ? 21 : S <= 1e6 ? 7 : 3;
        double ns[64], cpu[64], usr[64], sys[64], cold = 0;
        tt_mesh m;
        tt_mesh_init(&m);
        tt_tile_stats st;
        size_t peak = 0;
        for (int r = 0; r <= runs; r++) { /* run 0: cold */
            size_t base = cnt.cur;
            cnt.peak = base;
            struct rusage r0, r1;
            getrusage(RUSAGE_SELF, &r0);
            /* small trees: a measured run tiles the tree `reps` times, so that
             * clock()'s and getrusage()'s microsecond ticks stay below 1 % */
            int reps = r == 0 || S >= 1e5 ? 1 : (int)(1e5 / S);
            double wall = 0;
            clock_t c0 = clock();
            for (int k = 0; k < reps; k++) {
                if (tt_tile(ctx, t, NULL, &m, &st)) {
                    fprintf(stderr, "bench_mesher: %s\n", tt_context_message(ctx));
                    return 1;
                }
                wall += st.seconds;
            }
            clock_t c1 = clock();
            getrusage(RUSAGE_SELF, &r1);
            if (r == 0) {
                peak = cnt.peak - base; /* everything tt_tile allocates, mesh included */
                cold = st.seconds * 1e9 / S;
                continue;
            }
            double per = 1.0 / ((double)S * reps);
            ns[r - 1] = wall * 1e9 * per;
            cpu[r - 1] = (double)(c1 - c0) / CLOCKS_PER_SEC * 1e9 * per;
            usr[r - 1] = ((double)(r1.ru_utime.tv_sec - r0.ru_utime.tv_sec) * 1e9 +
                          (double)(r1.ru_utime.tv_usec - r0.ru_utime.tv_usec) * 1e3) * per;
            sys[r - 1] = ((double)(r1.ru_stime.tv_sec - r0.ru_stime.tv_sec) * 1e9 +
                          (double)(r1.ru_stime.tv_usec - r0.ru_stime.tv_usec) * 1e3) * per;
        }
        qsort(ns, (size_t)runs, sizeof ns[0], cmp_d);
        qsort(cpu, (size_t)runs, sizeof cpu[0], cmp_d);
        qsort(usr, (size_t)runs, sizeof usr[0], cmp_d);
        qsort(sys, (size_t)runs, sizeof sys[0], cmp_d);
        double med = ns[runs / 2], medc = cpu[runs / 2];
        if (S > 0.9e4 && S < 1.1e4)
            ns4 = medc;
        if (S > 0.9e7 && S < 1.1e7)
            ns7 = medc;
        printf("  %5s %10.0f %9zu %10zu %10zu %5d %9.1f %9.1f %9.1f %8.1f %8.1f %9.1f %10.1f %10.1f\n",
               dfs ? "dfs" : "bfs", S, nseg, st.quads, st.tilejoint_visits, runs, cold, med, medc, usr[runs / 2],
               sys[runs / 2], 1e3 / medc, ((double)peak + tree_bytes) / S, tree_bytes / S);
        fflush(stdout);
        tt_mesh_free(&m);
        tt_tree_destroy(t);
    }
    if (ns4 > 0 && ns7 > 0)
        printf("# %s: cpu ns/slab at 10^7 / at 10^4: %.2f (target <= 1.5)\n", dfs ? "dfs" : "bfs",
               ns7 / ns4);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("# max RSS of the process: %.0f MB\n", (double)ru.ru_maxrss / 1024.0);
    printf("# targets: <= 50 ns/slab, <= 400 bytes/slab (tree + tt_tile peak incl. the mesh)\n");
    tt_context_destroy(ctx);
    return 0;
}
