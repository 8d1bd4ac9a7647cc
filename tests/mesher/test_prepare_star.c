/* Symmetric n-furcations at level 0: a parent along +z (r 2) and three
 * children at angle a from its axis, 120 degrees apart (joint_fixture.h's
 * star), children r 0.4-0.9 of the parent's.  Every child ties with the
 * others for the tiler's straightest; preparation must shape the joint for
 * the child the tiler picks, and the straightest's first cross-section must
 * stand in front of the joint square (before: at 50-52 degrees it stood a
 * quarter joint radius from the joint, its square crossing the joint's, and
 * verification removed two of the three children). */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint.h"
#include "../joint_fixture.h"

static size_t level0_pairs(tt_context *ctx, const tt_tree *t)
{
    tt_mesh m;
    tt_mesh_init(&m);
    size_t n = SIZE_MAX;
    if (!tt_tile(ctx, t, NULL, &m, NULL))
        tt_mesh_self_intersections_(ctx, &m, &n);
    tt_mesh_free(&m);
    return n;
}

/* Prepared with verification (the default): all four segments kept, 0
 * intersecting pairs.  Prepared by the geometric rules alone (no
 * verification): already clean — the joint needs no repair.  Before the fix
 * 50 and 52 degrees lost two children, 48 one, and 55 of the 186 joints
 * self-intersected without verification. */
TEST(prepare_symmetric_trifurcation_keeps_its_children)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t cases = 0;
    for (int a = 20; a <= 80; a += 2)
        for (int k = 4; k <= 9; k++) {
            double rc = 0.2 * k; /* 0.4 .. 0.9 x the parent's r 2 */
            tt_tree *t = star(ctx, a, 3, 2, rc);
            CHECK(t);
            for (int verify = 0; verify < 2; verify++) {
                tt_prepare_options o;
                tt_prepare_options_default(&o);
                if (!verify)
                    o.verify_rounds = 0;
                tt_tree *p;
                tt_prepare_stats st;
                CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
                CHECK_MSG(tt_tree_segment_count(p) == 4,
                          "a %d rc %.1f verify %d: %zu segments (%zu branches removed)", a, rc,
                          verify, tt_tree_segment_count(p), st.branches_removed);
                size_t n = level0_pairs(ctx, p);
                CHECK_MSG(n == 0, "a %d rc %.1f verify %d: %zu intersecting face pairs", a, rc,
                          verify, n);
                if (verify)
                    CHECK_EQ(st.joints_widened, 0);
                tt_tree_destroy(p);
            }
            tt_tree_destroy(t);
            tt_clear_warnings(ctx);
            cases++;
        }
    CHECK_EQ(cases, 31 * 6);
    tt_context_destroy(ctx);
    return 0;
}

/* Children that leave near a corner of the joint square (a quadrant
 * boundary of the tiler, tile.c center_branches): the symmetric 4-star, whose
 * children lie along the up vector's axes, and near-symmetric trifurcations.
 * Prepared without verification the level-0 surface is clean, with it every
 * child is kept.  Before (the branches through the quads their azimuths fell
 * in, half beside them): the 4-star lost children in 112 of 182 cases, the
 * near-symmetric trifurcations in 11 of 184 (rc 0.4-0.9 rp, a 20-80 deg). */
TEST(prepare_branches_near_square_corners_keep_their_children)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t cases = 0;
    for (int nk = 3; nk <= 4; nk++)
        for (int a = 20; a <= 80; a += 2)
            for (int k = 4; k <= 9; k++) {
                double rc = 0.2 * k;
                tt_tree *t = nk == 4 ? star(ctx, a, 4, 2, rc)
                                     : jittered_star(ctx, a, 3, 2, rc, (uint64_t)(a * 100 + k));
                CHECK(t);
                if (tt_prepare_precondition_violations(ctx, t, 1.25, 4.0)) {
                    tt_tree_destroy(t); /* children too close to each other for their radii */
                    continue;
                }
                for (int verify = 0; verify < 2; verify++) {
                    tt_prepare_options o;
                    tt_prepare_options_default(&o);
                    if (!verify)
                        o.verify_rounds = 0;
                    tt_tree *p;
                    tt_prepare_stats st;
                    CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
                    CHECK_MSG(tt_tree_segment_count(p) == (size_t)nk + 1,
                              "%d children, a %d rc %.1f verify %d: %zu segments", nk, a, rc,
                              verify, tt_tree_segment_count(p));
                    size_t n = level0_pairs(ctx, p);
                    CHECK_MSG(n == 0, "%d children, a %d rc %.1f verify %d: %zu pairs", nk, a, rc,
                              verify, n);
                    tt_tree_destroy(p);
                }
                tt_tree_destroy(t);
                tt_clear_warnings(ctx);
                cases++;
            }
    printf("%zu joints meeting the preconditions\n", cases);
    CHECK(cases >= 340);
    tt_context_destroy(ctx);
    return 0;
}

/* Symmetric 5- and 6-stars: the straightest child's neighbours fell into
 * the quadrant it leans into (tile.c center_branches) and folded over its
 * next slab; verification then removed one child in every joint (176 of 176
 * 5-stars, 168 of 168 6-stars meeting the preconditions, a 20-80 deg, rc
 * 0.4-0.9 rp).  Now every child is kept, the level-0 surface clean. */
TEST(prepare_five_and_six_stars_keep_their_children)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t cases = 0;
    for (int nk = 5; nk <= 6; nk++)
        for (int a = 20; a <= 80; a += 2)
            for (int k = 4; k <= 9; k++) {
                double rc = 0.2 * k;
                tt_tree *t = star(ctx, a, nk, 2, rc), *p;
                CHECK(t);
                if (tt_prepare_precondition_violations(ctx, t, 1.25, 4.0)) {
                    tt_tree_destroy(t);
                    continue;
                }
                tt_prepare_stats st;
                CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
                CHECK_MSG(tt_tree_segment_count(p) == (size_t)nk + 1,
                          "%d children, a %d rc %.1f: %zu segments", nk, a, rc,
                          tt_tree_segment_count(p));
                size_t n = level0_pairs(ctx, p);
                CHECK_MSG(n == 0, "%d children, a %d rc %.1f: %zu pairs", nk, a, rc, n);
                tt_tree_destroy(p);
                tt_tree_destroy(t);
                tt_clear_warnings(ctx);
                cases++;
            }
    printf("%zu joints meeting the preconditions\n", cases);
    CHECK(cases >= 340);
    tt_context_destroy(ctx);
    return 0;
}

/* All-backward joints (every child at 90 degrees or more from the parent, no
 * straightest): the tiler turns the incoming segment's squares so the
 * children sit in their quadrants' middles, as it does for forward branches
 * (tile.c center_branches).  Before, children on the square's corners grew
 * out of a sibling's transition quad: the 4-star at 90 degrees had 3 pairs
 * with both quad splits tested, and the 6-star (1.8 mm of a 3 mm parent)
 * lost a child under the removal policy. */
TEST(tile_centres_the_children_of_all_backward_joints)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = star(ctx, 90, 4, 1, 1), *p;
    CHECK(t);
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
    CHECK_EQ(tt_tree_segment_count(p), 5);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_tile(ctx, p, NULL, &m, NULL));
    size_t n = SIZE_MAX;
    CHECK_OK(ctx, tt_mesh_self_intersection_pairs_split_(ctx, &m, &n, NULL, 0, 0));
    CHECK_MSG(n == 0, "4-star at 90 deg: %zu pairs with both quad splits", n);
    tt_mesh_free(&m);
    tt_tree_destroy(p);
    tt_tree_destroy(t);
    t = jittered_star(ctx, 90, 6, 3.0, 1.8, 0);
    CHECK(t);
    tt_prepare_options o;
    tt_prepare_options_default(&o);
    o.keep_radius_mm = o.keep_ratio = 0; /* removal allowed: none needed */
    CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
    CHECK_EQ(st.branches_removed, 0);
    CHECK_EQ(tt_tree_segment_count(p), 7);
    CHECK_EQ(level0_pairs(ctx, p), 0);
    tt_tree_destroy(p);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
