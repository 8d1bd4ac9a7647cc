/* bench_fit_joints: the radius-exact fit at joints, on the synthetic joint
 * cases of bench_fidelity (Y, T, 45° side, trifurcation, main + 2), as the
 * pipeline makes them: tt_prepare_with_target with verification of the
 * plain subdivided surface, tt_tile with tt_ring_scale_for_limit(), tt_subdivide
 * at level 2 with --fit none and with the default fit.
 *
 *   bench_fit_joints [target|prepared|input]   (default: all three)
 *   bench_fit_joints sweep    66 joints: Y 20-67 deg (children 0.4-0.9 of the
 *       parent's radius), side branches 23-90 deg (0.4-0.8), trifurcations
 *       and main + 2 at parent radius 2 and 2.5; per target the number with
 *       joint p95 <= 5 %, and a line for each that is not
 *
 * The tree the fit is given: "target" (tt_prepare_with_target's fit target,
 * the cleaned dense input the pipeline fits to), "prepared" (the tree the
 * base mesh was tiled from) or "input" (the tree as given).
 * Per case, measured against the same tree's ideal surface: joint
 * vertices (within TT_JOINT_ZONE joint radii of a joint centre) p95 and max
 * of |d| / r, the share under 5 %, the count at or over 25 %, tube p95, the
 * fit's time, self-intersecting face pairs of both surfaces (whole-mesh exact
 * test) and orientation.  Figures only; the target (issue 4): joint p95 <= 5 %. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"
#include "../joint_fixture.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* |d| / r of the joint vertices against `target`: share under 5 %, count
 * at or over 25 %. */
static tt_status joint_bins(tt_context *ctx, const tt_mesh *m, const tt_tree *target, double *under5,
                            size_t *over25)
{
    tt_ideal *id = NULL;
    tt_status st = tt_ideal_create(ctx, target, &id);
    size_t nj = 0, u = 0, o = 0;
    for (size_t i = 0; !st && i < m->point_count; i++) {
        tt_ideal_info info;
        double d = tt_ideal_distance(id, &m->points[3 * i], &info);
        if (!(info.joint_distance < TT_JOINT_ZONE * info.joint_radius))
            continue;
        double e = fabs(d) / (info.radius > 0 ? info.radius : 1.0);
        nj++;
        u += e < 0.05;
        o += e >= 0.25;
    }
    tt_ideal_destroy(id);
    *under5 = nj ? (double)u / (double)nj : 1.0;
    *over25 = o;
    return st;
}

static const char *const targets[] = {"target", "prepared", "input"};

/* The fitted surface's joint p95 against the tree the fit is given
 * (negative on failure); the two lines of figures when verbose, else one
 * line when it misses the target. */
static double run(tt_context *ctx, const char *name, tt_tree *input, int which, int verbose)
{
    double result = -1.0;
    if (!input) {
        printf("%s: %s\n", name, tt_context_message(ctx));
        return result;
    }
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.fit = TT_FIT_NONE; /* first the plain surface */
    tt_tree *p = NULL, *fit_target = NULL;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    tt_mesh base, plain, fitted;
    tt_mesh_init(&base);
    tt_mesh_init(&plain);
    tt_mesh_init(&fitted);
    tt_subdivide_stats ss;
    tt_fidelity fp, ff;
    tt_mesh_report rp, rf;
    tt_check_options co = {1};
    double u_plain = 0, u_fit = 0;
    size_t o_plain = 0, o_fit = 0;
    tt_status s = tt_prepare_for_surface(ctx, input, NULL, &so, &p, &fit_target, NULL);
    const tt_tree *target = which == 0 ? fit_target : which == 1 ? p : input;
    if (!s)
        s = tt_tile(ctx, p, &to, &base, NULL);
    if (!s)
        s = tt_subdivide(ctx, &base, target, &so, &plain, NULL);
    so.fit = TT_FIT_IDEAL;
    if (!s)
        s = tt_subdivide(ctx, &base, target, &so, &fitted, &ss);
    if (!s)
        s = tt_measure_fidelity(ctx, &plain, target, TT_JOINT_ZONE, &fp);
    if (!s)
        s = tt_measure_fidelity(ctx, &fitted, target, TT_JOINT_ZONE, &ff);
    if (!s)
        s = joint_bins(ctx, &plain, target, &u_plain, &o_plain);
    if (!s)
        s = joint_bins(ctx, &fitted, target, &u_fit, &o_fit);
    if (!s)
        s = tt_mesh_check(ctx, &plain, &co, &rp);
    if (!s)
        s = tt_mesh_check(ctx, &fitted, &co, &rf);
    if (s) {
        printf("%s: %s\n", name, tt_context_message(ctx));
    } else if (!verbose) {
        result = ff.joint_p95;
        if (result > 0.05)
            printf("  %-20s %-8s joint p95 %6.2f %% (plain %6.2f %%) <5%% %5.1f %%  folds held %zu, "
                   "guard held %zu\n",
                   name, targets[which], 100 * ff.joint_p95, 100 * fp.joint_p95, 100 * u_fit,
                   ss.fit_folds_held, ss.fit_guard_held);
    } else {
        result = ff.joint_p95;
        printf("%-20s %-8s none : joint p95 %6.2f %% max %5.1f %% <5%% %5.1f %% >=25%% %3zu  "
               "tube p95 %5.2f %%  selfint %zu\n",
               name, targets[which], 100 * fp.joint_p95, 100 * fp.joint_max,
               100 * u_plain, o_plain, 100 * fp.tube_p95, rp.self_intersections);
        printf("%-20s %-8s ideal: joint p95 %6.2f %% max %5.1f %% <5%% %5.1f %% >=25%% %3zu  "
               "tube p95 %5.2f %%  selfint %zu  oriented %d  fit %.3f s  (%zu joint v, "
               "spanned %zu folds %zu guard %zu)\n",
               name, targets[which], 100 * ff.joint_p95, 100 * ff.joint_max,
               100 * u_fit, o_fit, 100 * ff.tube_p95, rf.self_intersections, rf.oriented,
               ss.seconds_fit, ff.joint_vertices, ss.fit_spanned, ss.fit_folds_held,
               ss.fit_guard_held);
    }
    tt_clear_warnings(ctx);
    tt_mesh_free(&base);
    tt_mesh_free(&plain);
    tt_mesh_free(&fitted);
    tt_tree_destroy(p);
    tt_tree_destroy(fit_target);
    tt_tree_destroy(input);
    return result;
}

/* One family of the sweep: parent radius pr, angles shifted by da degrees,
 * child radii scaled by rs; *pass and *total count the cases. */
static void sweep_family(tt_context *ctx, int which, double pr, double da, double rs, int *pass,
                         int *total)
{
    char nm[64];
    const double ya[] = {20, 30, 45, 60}, yr[] = {1.0, 1.5, 1.8};
    const double sa[] = {30, 45, 60, 75, 90}, sr[] = {0.8, 1.2, 1.6}, ta[] = {30, 45, 60};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) {
            snprintf(nm, sizeof nm, "Y %g r%g/%g", ya[i] + da, rs * yr[j], pr);
            double e = run(ctx, nm, star(ctx, ya[i] + da, 2, pr, rs * yr[j]), which, 0);
            *pass += e >= 0 && e <= 0.05, (*total)++;
        }
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 3; j++) {
            snprintf(nm, sizeof nm, "side %g r%g/%g", sa[i] - da, rs * sr[j], pr);
            double e = run(ctx, nm, main_and_side(ctx, sa[i] - da, 1, pr, rs * sr[j]), which, 0);
            *pass += e >= 0 && e <= 0.05, (*total)++;
        }
    for (int i = 0; i < 3; i++) {
        snprintf(nm, sizeof nm, "tri %g r%g/%g", ta[i] + da, rs * 1.2, pr);
        double e = run(ctx, nm, star(ctx, ta[i] + da, 3, pr, rs * 1.2), which, 0);
        *pass += e >= 0 && e <= 0.05, (*total)++;
        snprintf(nm, sizeof nm, "main+2 %g r%g/%g", ta[i] + 15 + da, rs, pr);
        e = run(ctx, nm, main_and_side(ctx, ta[i] + 15 + da, 2, pr, rs), which, 0);
        *pass += e >= 0 && e <= 0.05, (*total)++;
    }
}

int main(int argc, char **argv)
{
    tt_context *ctx = tt_context_create(NULL);
    if (argc > 1 && !strcmp(argv[1], "sweep")) {
        for (int u = 0; u < 2; u++) {
            int pass = 0, total = 0;
            sweep_family(ctx, u, 2.0, 0.0, 1.0, &pass, &total);
            sweep_family(ctx, u, 2.5, 7.0, 1.1, &pass, &total);
            printf("%-8s sweep: %d of %d joints with joint p95 <= 5 %%\n", targets[u], pass, total);
        }
        tt_context_destroy(ctx);
        return 0;
    }
    int from = 0, to = 2;
    for (int k = 0; k < 3; k++)
        if (argc > 1 && !strcmp(argv[1], targets[k]))
            from = to = k;
    for (int u = from; u <= to; u++) {
        run(ctx, "Y 2x30", star(ctx, 30, 2, 2, 1.5), u, 1);
        run(ctx, "T 90", main_and_side(ctx, 90, 1, 2, 1.2), u, 1);
        run(ctx, "45 side", main_and_side(ctx, 45, 1, 2, 1), u, 1);
        run(ctx, "trifurcation 3x45", star(ctx, 45, 3, 2, 1.2), u, 1);
        run(ctx, "main+2 60", main_and_side(ctx, 60, 2, 2, 1), u, 1);
    }
    tt_context_destroy(ctx);
    return 0;
}
