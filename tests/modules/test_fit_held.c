/* Moves the fit holds back (folds, new intersecting pairs) grow back as far
 * as they can (the fit's regrow, mesher/src/fit_hold.c): the held-back walls end where they meet,
 * not where subdivision put them. */
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../prepare_fixture.h"

/* Guarantee-family tree 91 (radius jumps): its root's 7.2 mm ball (a x 1.8
 * jump, the prepared tree lowers it to 6.1) lies 1.1 mm into the 3.4 mm
 * ball of a grandchild's jump, and both walls fit out onto their balls
 * towards each other.  The guard halved the move of the face that moved
 * more, all four corners at once, until the pair was gone: up to 6 halvings,
 * both walls back near where subdivision put them, 1 mm inside their balls
 * (joint p95 16.1 % against the fit target, over issue 3's 15 %).  Grown
 * back one halving at a time, each vertex as far as it folds nothing and
 * meets no face anew: 2.3 %, with no intersecting pair and no new one. */
TEST(fit_held_moves_grow_back)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = guarantee_tree(ctx, 91), *pt = NULL, *fit = NULL;
    CHECK_MSG(t, "guarantee tree 91: %s", tt_context_message(ctx));
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    /* a clean prepared surface, as by the clean-by-removal policy: with its
     * main vessels kept, the tree keeps pairs the guard then holds broadly
     * (joint p95 44 %, tube p95 21 %) */
    tt_prepare_options po;
    tt_prepare_options_default(&po);
    removal_policy(&po);
    CHECK_OK(ctx, tt_prepare_for_surface(ctx, t, &po, &so, &pt, &fit, NULL));
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    tt_mesh base, m;
    tt_mesh_init(&base);
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_tile(ctx, pt, &to, &base, NULL));
    tt_subdivide_stats ss;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, fit, &so, &m, &ss));
    printf("tree 91 level 2 vs its fit target: joint p95 %.2f %% (before the fit %.2f %%), tube p95 "
           "%.2f %%; pairs held %zu, folds held %zu, moves grown back %zu\n",
           100 * ss.after_fit.joint_p95, 100 * ss.before_fit.joint_p95, 100 * ss.after_fit.tube_p95,
           ss.fit_guard_held, ss.fit_folds_held, ss.fit_regrown);
    CHECK(ss.fitted && ss.after_fit.joint_vertices > 300);
    CHECK_MSG(ss.fit_guard_held > 0, "the case no longer needs the guard");
    CHECK_MSG(ss.after_fit.joint_p95 <= 0.05, "joint p95 %.2f %% against the fit target",
              100 * ss.after_fit.joint_p95);
    CHECK_MSG(ss.after_fit.tube_p95 <= 0.01, "tube p95 %.2f %% against the fit target",
              100 * ss.after_fit.tube_p95);
    CHECK(ss.fit_regrown > 0);
    CHECK_EQ(ss.fit_new_intersections, 0);
    size_t n = 1;
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_report rep;
    tt_check_options co = {0};
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, &co, &rep));
    CHECK(rep.manifold && rep.oriented);
    tt_mesh_free(&base);
    tt_mesh_free(&m);
    tt_tree_destroy(pt);
    tt_tree_destroy(fit);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
