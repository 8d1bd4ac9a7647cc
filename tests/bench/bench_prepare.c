/* bench_prepare: where preparation's time goes (issue 15 item 5).
 *
 *   bench_prepare [--level N] [--runs K] [random SLABS SEED | TREE.{swc,vtp,tre} [SCALE]] ...
 *   (default: --level 2, random 10000 7)
 *
 * Prepares each tree as `tubetree mesh --level N` does (tt_prepare_for_surface:
 * at level > 0 the verification surface is the plain subdivided surface) and
 * prints the wall time (median of K runs), the verification rounds, the
 * repairs, the pairs left and the prepared tree's size.  Figures only; the
 * target (issue 15): a 10^4-slab random tree in <= 2 s at the default level.
 * For a repeatable profile: valgrind --tool=callgrind bench_prepare --runs 1 ... */
#include "tubetree/modules.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void run(tt_context *ctx, const char *name, const tt_tree *input, int level, int runs)
{
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = level;
    double times[64];
    tt_prepare_stats ps;
    tt_tree *t = NULL, *target = NULL;
    for (int r = 0; r < runs; r++) {
        tt_tree_destroy(t);
        tt_tree_destroy(target);
        t = target = NULL;
        memset(&ps, 0, sizeof ps);
        double t0 = tt_clock_seconds();
        tt_status st = tt_prepare_for_surface(ctx, input, NULL, &so, &t, &target, &ps);
        times[r] = tt_clock_seconds() - t0;
        tt_clear_warnings(ctx);
        if (st) {
            printf("%s: prepare failed: %s\n", name, tt_context_message(ctx));
            return;
        }
    }
    qsort(times, (size_t)runs, sizeof *times, cmpd);
    printf("%-28s level %d: %zu slabs in, prepared %.3f s (median of %d; min %.3f), "
           "%zu rounds, %zu repairs, %zu branches removed, %zu pairs left (%zu foreign), "
           "%zu segments %zu sections out\n",
           name, level, tt_tree_slab_count(input), times[runs / 2], runs, times[0],
           ps.verify_rounds, ps.joints_widened, ps.branches_removed, ps.self_intersections_left,
           ps.self_intersections_foreign, ps.segments_out, ps.sections_out);
    fflush(stdout);
    tt_tree_destroy(t);
    tt_tree_destroy(target);
}

int main(int argc, char **argv)
{
    tt_context *ctx = tt_context_create(NULL);
    int level = 2, runs = 1, any = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--level") && i + 1 < argc) {
            level = atoi(argv[++i]);
            continue;
        }
        if (!strcmp(argv[i], "--runs") && i + 1 < argc) {
            runs = atoi(argv[++i]);
            runs = runs < 1 ? 1 : runs > 64 ? 64 : runs;
            continue;
        }
        tt_tree *t = NULL;
        char name[300];
        tt_status st;
        any = 1;
        if (!strcmp(argv[i], "random") && i + 2 < argc) {
            tt_random_tree_options ro;
            tt_random_tree_options_default(&ro);
            ro.target_slabs = (size_t)atof(argv[i + 1]);
            ro.seed = strtoull(argv[i + 2], NULL, 10);
            snprintf(name, sizeof name, "random %s seed %s", argv[i + 1], argv[i + 2]);
            st = tt_tree_random(ctx, &ro, &t);
            i += 2;
        } else {
            const char *path = argv[i];
            size_t n = strlen(path);
            double scale = i + 1 < argc ? atof(argv[i + 1]) : 0;
            snprintf(name, sizeof name, "%s", strrchr(path, '/') ? strrchr(path, '/') + 1 : path);
            if (n > 4 && !strcmp(path + n - 4, ".vtp"))
                st = tt_vmtk_read(ctx, path, NULL, 0, &t);
            else if (n > 4 && !strcmp(path + n - 4, ".tre"))
                st = tt_tre_read(ctx, path, &t);
            else
                st = tt_swc_read(ctx, path, &t);
            if (scale > 0) {
                i++;
                if (!st)
                    tt_tree_scale(t, scale);
            }
        }
        if (st)
            printf("%s: %s\n", name, tt_context_message(ctx));
        else
            run(ctx, name, t, level, runs);
        tt_tree_destroy(t);
    }
    if (!any) {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.target_slabs = 10000;
        ro.seed = 7;
        tt_tree *t = NULL;
        if (tt_tree_random(ctx, &ro, &t))
            printf("random 10000 seed 7: %s\n", tt_context_message(ctx));
        else
            run(ctx, "random 10000 seed 7", t, level, runs);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}
