/* Symmetric trifurcations at level 2, prepared as the prepare stage does
 * (tt_prepare_for_surface: the plain level-2 surface verified): the three
 * children are kept and the level-2 surface the pipeline outputs (ring scale
 * for the limit, default fit) has no intersecting face pair.  Before the fix
 * 50 and 52 degrees kept one child of three (rc 1.2 and 1.6), 48 degrees two
 * (rc 1.6), after five widened joints and six rounds. */
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../joint_fixture.h"

TEST(prepare_symmetric_trifurcation_level2_keeps_its_children)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    for (int a = 40; a <= 64; a += 2)
        for (int k = 0; k < 2; k++) {
            double rc = k ? 1.6 : 1.2;
            tt_tree *t = star(ctx, a, 3, 2, rc), *p, *target;
            CHECK(t);
            tt_prepare_stats st;
            CHECK_OK(ctx, tt_prepare_for_surface(ctx, t, NULL, &so, &p, &target, &st));
            CHECK_MSG(tt_tree_segment_count(p) == 4,
                      "a %d rc %.1f: %zu segments (%zu branches removed, %zu joints widened)", a,
                      rc, tt_tree_segment_count(p), st.branches_removed, st.joints_widened);
            CHECK_EQ(st.self_intersections_left, 0);
            tt_tile_options to;
            tt_tile_options_default(&to);
            to.ring_scale = tt_ring_scale_for_limit();
            tt_mesh base, m;
            tt_mesh_init(&base);
            tt_mesh_init(&m);
            CHECK_OK(ctx, tt_tile(ctx, p, &to, &base, NULL));
            CHECK_OK(ctx, tt_subdivide(ctx, &base, target, &so, &m, NULL));
            size_t n = 0;
            CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
            CHECK_MSG(n == 0, "a %d rc %.1f: %zu intersecting face pairs at level 2", a, rc, n);
            tt_mesh_free(&base);
            tt_mesh_free(&m);
            tt_tree_destroy(p);
            tt_tree_destroy(target);
            tt_tree_destroy(t);
            tt_clear_warnings(ctx);
        }
    tt_context_destroy(ctx);
    return 0;
}
