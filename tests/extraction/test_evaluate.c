/* tt_tree_compare: the Rotterdam metrics on trees we can reason about. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <string.h>

static double shift_z; /* added to every z */

/* A T: trunk along x (r = 2), a branch along y from its middle (r = 1). */
static tt_tree *tee(tt_context *ctx, double dx, double dy, double rscale, int with_branch,
                    int with_spur)
{
    tt_tree *t = NULL;
    if (tt_tree_create(ctx, &t))
        return NULL;
    tt_section a[11], b[10], c[10], s[2];
    for (int i = 0; i < 11; ++i) {
        a[i].c[0] = i * 2.0 + dx;
        a[i].c[1] = dy;
        a[i].c[2] = shift_z;
        a[i].r = 2.0 * rscale;
    }
    int32_t trunk, mid;
    tt_tree_add_segment(ctx, t, -1, 6, a, &trunk);       /* x = 0..10 */
    tt_tree_add_segment(ctx, t, trunk, 5, a + 6, &mid);  /* x = 12..20 */
    (void)mid;
    if (with_branch) {
        for (int i = 0; i < 10; ++i) {
            b[i].c[0] = 10.0 + dx;
            b[i].c[1] = (i + 1) * 2.0 + dy;
            b[i].c[2] = shift_z;
            b[i].r = 1.0 * rscale;
        }
        tt_tree_add_segment(ctx, t, trunk, 10, b, NULL);
    }
    if (with_spur) { /* a short stub inside the trunk, pointing down */
        s[0].c[0] = 10.0 + dx;
        s[0].c[1] = -1.0 + dy;
        s[0].c[2] = shift_z;
        s[0].r = 1.0;
        s[1] = s[0];
        s[1].c[1] = -1.5 + dy;
        tt_tree_add_segment(ctx, t, trunk, 2, s, NULL);
    }
    (void)c;
    return t;
}

TEST(compare_identical_trees)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *r = tee(ctx, 0, 0, 1, 1, 0);
    tt_compare_result res;
    CHECK_OK(ctx, tt_tree_compare(ctx, r, r, NULL, &res));
    CHECK_NEAR(res.ov, 1.0, 1e-12);
    CHECK_NEAR(res.of, 1.0, 1e-12);
    CHECK_NEAR(res.ot, 1.0, 1e-12);
    CHECK(res.ai_mm < 0.01);
    CHECK(res.radius_error_median < 1e-9);
    CHECK_EQ(res.ref_branches, 3);
    CHECK_EQ(res.ref_branches_found, 3);
    CHECK_EQ(res.ext_branches_spurious, 0);
    tt_tree_destroy(r);
    tt_context_destroy(ctx);
    return 0;
}

TEST(compare_shifted_and_scaled)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *r = tee(ctx, 0, 0, 1, 1, 0);
    /* shifted along z by 0.5 mm (within every radius), radii 20 % too large */
    tt_compare_result res;
    shift_z = 0.5;
    tt_tree *e = tee(ctx, 0, 0, 1.2, 1, 0);
    shift_z = 0.0;
    CHECK_OK(ctx, tt_tree_compare(ctx, e, r, NULL, &res));
    CHECK(res.ov > 0.9);
    CHECK_NEAR(res.ai_mm, 0.5, 0.02);
    CHECK_NEAR(res.radius_error_median, 0.2, 0.02);
    CHECK(res.radius_error_mean > 0.15);
    tt_tree_destroy(e);
    /* far away: nothing matches */
    e = tee(ctx, 100, 100, 1, 1, 0);
    CHECK_OK(ctx, tt_tree_compare(ctx, e, r, NULL, &res));
    CHECK_NEAR(res.ov, 0.0, 1e-12);
    CHECK_EQ(res.ref_branches_found, 0);
    CHECK_EQ(res.ext_branches_spurious, res.ext_branches);
    tt_tree_destroy(e);
    tt_tree_destroy(r);
    tt_context_destroy(ctx);
    return 0;
}

TEST(compare_missing_and_spurious_branches)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *r = tee(ctx, 0, 0, 1, 1, 0);
    tt_tree *e = tee(ctx, 0, 0, 1, 0, 1); /* branch missing, a spur inside the trunk */
    tt_compare_result res;
    CHECK_OK(ctx, tt_tree_compare(ctx, e, r, NULL, &res));
    CHECK_EQ(res.ref_branches, 3);
    CHECK_EQ(res.ref_branches_found, 2);
    CHECK_EQ(res.ext_branches_spurious, 1);
    CHECK(res.fn > 0);
    CHECK(res.ov < 0.9);
    /* OF: the trunk is matched from the root on, the branch not: OF < 1 */
    CHECK(res.of < 1.0 && res.of > 0.5);
    /* counting only branches of mean radius >= 1.5 mm ignores the branch */
    tt_compare_options o;
    tt_compare_options_default(&o);
    o.branch_min_radius_mm = 1.5;
    CHECK_OK(ctx, tt_tree_compare(ctx, e, r, &o, &res));
    CHECK_EQ(res.ref_branches, 2);
    CHECK_EQ(res.ref_branches_found, 2);
    tt_tree_destroy(e);
    tt_tree_destroy(r);
    tt_context_destroy(ctx);
    return 0;
}
