/* bench_fit: the radius-exact fit (tt_subdivide with TT_FIT_IDEAL) against
 * plain Catmull–Clark (--fit none) on prepared trees, as `tubetree mesh`
 * does it (tt_prepare_with_target verifying the plain level-2 surface, the
 * fit to the fit target): time of tt_subdivide both ways, fidelity to the
 * INPUT tree's ideal surface (tube mean / p95, joint p95, relative to the
 * local radius; the fitted surface also against its target), the fit's own
 * counts, and self-intersecting face pairs of both surfaces (whole-mesh
 * exact test, so the fit's guard is checked independently).
 *
 *   bench_fit [random SLABS SEED | TREE.{swc,vtp,tre} [SCALE]] ...
 *   (default: random 1000 1, random 10000 7)
 *   FIT_TARGET=prepared: fit to the prepared tree's own round cones (the
 *   figures before the fit target existed); FIT_RELAX, FIT_CHECK,
 *   FIT_BLEND_END, FIT_MAX_STEP override those tt_subdivide_options
 * Figures only; the targets (issue 4, level 2): tube p95 <= 1 %, joint p95
 * <= 5 %, fit time within ~2x of --fit none, no new self-intersections. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void run(tt_context *ctx, const char *name, tt_tree *input)
{
    tt_tree *t = NULL, *target = NULL;
    tt_subdivide_options vo;
    tt_subdivide_options_default(&vo);
    double tp = now();
    if (tt_prepare_for_surface(ctx, input, NULL, &vo, &t, &target, NULL)) {
        printf("%s: prepare failed: %s\n", name, tt_context_message(ctx));
        return;
    }
    tp = now() - tp;
    const char *ft = getenv("FIT_TARGET");
    const tt_tree *fit = ft && !strcmp(ft, "prepared") ? t : target;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    tt_mesh base, plain, fitted;
    tt_mesh_init(&base);
    tt_mesh_init(&plain);
    tt_mesh_init(&fitted);
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    tt_subdivide_stats st;
    double t0 = now(), t1 = t0, t2 = t0;
    so.fit = TT_FIT_NONE;
    tt_status s = tt_tile(ctx, t, &to, &base, NULL);
    if (!s) {
        t0 = now();
        s = tt_subdivide(ctx, &base, t, &so, &plain, NULL);
        t1 = now();
    }
    so.fit = TT_FIT_IDEAL;
    if (getenv("FIT_RELAX"))
        so.fit_relax = atoi(getenv("FIT_RELAX"));
    if (getenv("FIT_CHECK"))
        so.fit_check = atoi(getenv("FIT_CHECK"));
    if (getenv("FIT_BLEND_END"))
        so.fit_blend_end = atof(getenv("FIT_BLEND_END"));
    if (getenv("FIT_MAX_STEP"))
        so.fit_max_step = atof(getenv("FIT_MAX_STEP"));
    if (!s)
        s = tt_subdivide(ctx, &base, fit, &so, &fitted, &st);
    t2 = now();
    tt_fidelity fp, ff, fo;
    tt_mesh_report rp, rf;
    tt_check_options co = {1};
    if (!s)
        s = tt_measure_fidelity(ctx, &plain, input, TT_JOINT_ZONE, &fp);
    if (!s)
        s = tt_measure_fidelity(ctx, &fitted, input, TT_JOINT_ZONE, &ff);
    if (!s)
        s = tt_measure_fidelity(ctx, &fitted, fit, TT_JOINT_ZONE, &fo);
    if (!s)
        s = tt_mesh_check(ctx, &plain, &co, &rp);
    if (!s)
        s = tt_mesh_check(ctx, &fitted, &co, &rf);
    if (s) {
        printf("%s: %s\n", name, tt_context_message(ctx));
    } else {
        printf("%-24s %zu slabs, %zu quads at level 2 (prepared in %.2f s; fit to the %s, "
               "%zu sections; figures vs the input)\n", name, tt_tree_slab_count(t),
               fitted.face_count, tp, fit == t ? "prepared tree" : "fit target",
               tt_tree_section_count(fit));
        printf("  none : %6.2f s  tube mean %5.2f %% p95 %6.2f %%  joint p95 %6.2f %%  selfint %zu\n",
               t1 - t0, 100 * fp.tube_mean_signed, 100 * fp.tube_p95, 100 * fp.joint_p95,
               rp.self_intersections);
        printf("  ideal: %6.2f s (fit %.2f s)  tube mean %5.2f %% p95 %6.2f %% max %5.1f %%  "
               "joint p95 %6.2f %% max %5.1f %%  selfint %zu  oriented %d\n",
               t2 - t1, st.seconds_fit, 100 * ff.tube_mean_signed, 100 * ff.tube_p95,
               100 * ff.tube_max, 100 * ff.joint_p95, 100 * ff.joint_max, rf.self_intersections,
               rf.oriented);
        printf("         moved %zu of %zu, max step %.2f r, unreached %zu, folds held %zu, "
               "new pairs held %zu, grown back %zu, left %zu\n",
               st.moved_vertices, fitted.point_count, st.max_step, st.fit_unreached,
               st.fit_folds_held, st.fit_guard_held, st.fit_regrown, st.fit_new_intersections);
        printf("         vs its target: tube p95 %6.2f %%  joint p95 %6.2f %%\n",
               100 * fo.tube_p95, 100 * fo.joint_p95);
    }
    tt_clear_warnings(ctx);
    tt_mesh_free(&base);
    tt_mesh_free(&plain);
    tt_mesh_free(&fitted);
    tt_tree_destroy(t);
    tt_tree_destroy(target);
}

static void random_case(tt_context *ctx, size_t slabs, unsigned long long seed)
{
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = seed;
    ro.target_slabs = slabs;
    tt_tree *t = NULL;
    char name[64];
    snprintf(name, sizeof name, "random %zu seed %llu", slabs, seed);
    if (tt_tree_random(ctx, &ro, &t))
        printf("%s: %s\n", name, tt_context_message(ctx));
    else
        run(ctx, name, t);
    tt_tree_destroy(t);
}

int main(int argc, char **argv)
{
    tt_context *ctx = tt_context_create(NULL);
    if (argc < 2) {
        random_case(ctx, 1000, 1);
        random_case(ctx, 10000, 7);
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "random") && i + 2 < argc) {
            random_case(ctx, (size_t)atof(argv[i + 1]), strtoull(argv[i + 2], NULL, 10));
            i += 2;
            continue;
        }
        const char *path = argv[i];
        size_t n = strlen(path);
        double scale = i + 1 < argc ? atof(argv[i + 1]) : 0;
        tt_tree *t = NULL;
        tt_status s;
        if (n > 4 && !strcmp(path + n - 4, ".vtp"))
            s = tt_vmtk_read(ctx, path, NULL, 0, &t);
        else if (n > 4 && !strcmp(path + n - 4, ".tre"))
            s = tt_tre_read(ctx, path, &t);
        else
            s = tt_swc_read(ctx, path, &t);
        if (scale > 0) {
            i++;
            if (!s)
                tt_tree_scale(t, scale);
        }
        if (s)
            printf("%s: %s\n", path, tt_context_message(ctx));
        else
            run(ctx, path, t);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}
