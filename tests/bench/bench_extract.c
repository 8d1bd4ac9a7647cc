/* bench_extract: vessel extraction end to end, seconds per step and peak RSS.
 *   bench_extract cta [PATH]    the chest CTA (default ../shared/data/chest-cta/ct.nii.gz)
 *   bench_extract phantom [NX NY NZ]   a phantom (default 512 x 512 x 300), seeded at its root
 * Targets (issue 5): chest CTA <= 10 s on 2 cores; 512x512x300 phantom <= 60 s, <= 4 GB. */
#include "tubetree/extraction.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double peak_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

static void print_stats(const tt_extract_stats *s)
{
    printf("  extract total %.2f s: smooth %.2f, lumen %.2f (vesselness %.2f), distance %.2f, thinning %.2f, "
           "graph %.2f, centerline %.2f\n",
           s->seconds_total, s->seconds_smooth, s->seconds_lumen, s->seconds_vesselness, s->seconds_distance,
           s->seconds_thinning, s->seconds_graph, s->seconds_centerline);
    printf("  box %zu voxels, lumen %zu, skeleton %zu, branches %zu, spurs pruned %zu, "
           "cycles broken %zu, HU %.0f..%.0f, seed (%.1f, %.1f, %.1f)\n",
           s->roi_voxels, s->lumen_voxels, s->skeleton_voxels, s->branches, s->spurs_pruned,
           s->cycles_broken, s->low_hu, s->high_hu, s->seed_used[0], s->seed_used[1],
           s->seed_used[2]);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "phantom";
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    tt_tree *truth = NULL, *got = NULL;
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    double t0 = now();
    if (strcmp(what, "cta") == 0) {
        const char *path = argc > 2 ? argv[2] : "../shared/data/chest-cta/ct.nii.gz";
        if (tt_volume_read(ctx, path, NULL, &vol) != TT_OK) {
            fprintf(stderr, "bench_extract: %s\n", tt_context_message(ctx));
            return 1;
        }
        printf("chest CTA %s: %zux%zux%zu = %.2f M voxels, read %.2f s\n", path, vol.dim[0],
               vol.dim[1], vol.dim[2], (double)tt_volume_voxel_count(&vol) / 1e6, now() - t0);
    } else {
        tt_phantom_options po;
        tt_phantom_options_default(&po);
        po.dim[0] = argc > 2 ? (size_t)atol(argv[2]) : 512;
        po.dim[1] = argc > 3 ? (size_t)atol(argv[3]) : 512;
        po.dim[2] = argc > 4 ? (size_t)atol(argv[4]) : 300;
        if (tt_phantom_tree(ctx, &po, &truth) != TT_OK ||
            tt_phantom_volume(ctx, &po, truth, &vol) != TT_OK) {
            fprintf(stderr, "bench_extract: %s\n", tt_context_message(ctx));
            return 1;
        }
        printf("phantom %zux%zux%zu = %.1f M voxels at %.2f mm, made in %.2f s\n", po.dim[0],
               po.dim[1], po.dim[2], (double)tt_volume_voxel_count(&vol) / 1e6, po.spacing[0],
               now() - t0);
        eo.has_seed = 1;
        memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
    }
    double mb0 = peak_mb();
    tt_extract_stats st;
    double t1 = now();
    if (tt_extract(ctx, &vol, &eo, &got, &st) != TT_OK) {
        fprintf(stderr, "bench_extract: %s\n", tt_context_message(ctx));
        return 1;
    }
    printf("  tt_extract %.2f s wall (threads %d)\n", now() - t1, eo.threads);
    print_stats(&st);
    if (truth) {
        tt_compare_result r;
        tt_compare_options co;
        tt_compare_options_default(&co);
        co.branch_min_radius_mm = 1.5 * vol.spacing[0];
        tt_tree_compare(ctx, got, truth, &co, &r);
        printf("  OV %.3f OF %.3f OT %.3f AI %.3f mm, radius error median %.3f (signed mean %+.3f), branches "
               "found %zu/%zu, spurious %zu\n",
               r.ov, r.of, r.ot, r.ai_mm, r.radius_error_median, r.radius_error_mean, r.ref_branches_found,
               r.ref_branches, r.ext_branches_spurious);
    }
    printf("  peak RSS %.0f MB (%.0f MB before tt_extract)\n", peak_mb(), mb0);
    tt_tree_destroy(truth);
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}
