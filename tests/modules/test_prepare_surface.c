/* tt_prepare verifying the subdivided surface (tt_prepare_subdivided_surface):
 * the issue-3 target at level 2. */
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../prepare_fixture.h"

/* Random trees meeting the preconditions (the level-0 test's family, a
 * smaller set: each verification round subdivides): the level-2 surface the
 * pipeline outputs (ring scale for the limit, default fit) has no
 * intersecting face pair when preparation verified the plain subdivided
 * surface (tt_prepare_for_surface, as the prepare stage does; the fit adds no
 * pair).  Prepared with level-0 verification only, or none, some of them
 * self-intersect at level 2. */
TEST(prepare_random_trees_clean_at_level2)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    size_t used = 0, dirty_l0_verified = 0, dirty_unverified = 0;
    for (uint64_t seed = 1; used < 25 && seed <= 400; seed++) {
        tt_tree *t = guarantee_tree(ctx, seed);
        if (!t)
            continue;
        used++;
        for (int mode = 0; mode < 3; mode++) {
            tt_prepare_options o;
            tt_prepare_options_default(&o);
            removal_policy(&o);
            if (mode == 2)
                o.verify_rounds = 0;
            tt_tree *p;
            tt_prepare_stats st;
            if (mode == 0) /* as the prepare stage: the plain level-2 surface verified */
                CHECK_OK(ctx, tt_prepare_for_surface(ctx, t, &o, &so, &p, NULL, &st));
            else
                CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
            tt_mesh m;
            tt_mesh_init(&m);
            CHECK_OK(ctx, tt_prepare_subdivided_surface(ctx, p, &so, &m));
            size_t n = 0;
            CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
            if (mode == 0) {
                CHECK_MSG(n == 0, "seed %u: %zu intersecting face pairs at level 2",
                          (unsigned)seed, n);
                CHECK_EQ(st.self_intersections_left, 0);
                tt_mesh_report rep;
                tt_check_options co = {0};
                CHECK_OK(ctx, tt_mesh_check(ctx, &m, &co, &rep));
                CHECK(rep.manifold && rep.oriented);
            } else if (mode == 1) {
                dirty_l0_verified += n > 0;
            } else {
                dirty_unverified += n > 0;
            }
            tt_mesh_free(&m);
            tt_tree_destroy(p);
        }
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("%zu trees clean at level 2; verified at level 0 only %zu, unverified %zu "
           "self-intersect\n", used, dirty_l0_verified, dirty_unverified);
    CHECK_EQ(used, 25);
    CHECK(dirty_unverified > 0);
    CHECK(dirty_l0_verified > 0);
    tt_context_destroy(ctx);
    return 0;
}
