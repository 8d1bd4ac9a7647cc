/* The foundation: context errors/warnings, tree construction from points. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <string.h>

TEST(context_error_and_warnings)
{
    tt_context *ctx = tt_context_create(NULL);
    CHECK(ctx);
    CHECK_EQ(tt_context_status(ctx), TT_OK);
    CHECK(strcmp(tt_context_message(ctx), "") == 0);
    CHECK_EQ(tt_error(ctx, TT_ERR_PARSE, "line %d: bad", 7), TT_ERR_PARSE);
    CHECK(strcmp(tt_context_message(ctx), "line 7: bad") == 0);
    CHECK(strcmp(tt_status_name(TT_ERR_PARSE), "TT_ERR_PARSE") == 0);
    tt_warn(ctx, "first %s", "warning");
    tt_warn(ctx, "second");
    CHECK_EQ(tt_warning_count(ctx), 2);
    CHECK(strcmp(tt_warning(ctx, 0), "first warning") == 0);
    CHECK(tt_warning(ctx, 2) == NULL);
    tt_context_destroy(ctx);
    tt_context_destroy(NULL);
    return 0;
}

TEST(tree_from_points_basic)
{
    tt_context *ctx = tt_context_create(NULL);
    /* a Y: 0-1-2 (joint at 2), 2-3-4, 2-5-6, given in shuffled order */
    double xyz[] = {0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 1, 3, 0, 2, 4, 0, -1, 3, 0, -2, 4};
    double r[] = {1, 1, 1, .5, .5, .5, .5};
    int64_t par[] = {-1, 0, 1, 2, 3, 2, 5};
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_from_points(ctx, 7, xyz, r, par, NULL, &t));
    CHECK_EQ(tt_tree_segment_count(t), 3);
    CHECK_EQ(tt_tree_component_count(t), 1);
    CHECK_EQ(tt_tree_slab_count(t), 6);
    const tt_segment *s = tt_tree_segments(t);
    CHECK_EQ(s[0].parent, -1);
    CHECK_EQ(s[0].count, 3);
    CHECK_EQ(s[1].parent, 0);
    CHECK_EQ(s[2].parent, 0);
    CHECK_EQ(s[1].count, 3); /* joint copy + 2 */
    tt_tree_destroy(t);

    /* cycle */
    int64_t cyc[] = {-1, 0, 3, 2};
    double xyz4[12] = {0};
    double r4[] = {1, 1, 1, 1};
    CHECK_EQ(tt_tree_from_points(ctx, 4, xyz4, r4, cyc, NULL, &t), TT_ERR_TOPOLOGY);
    CHECK(t == NULL);
    CHECK(strstr(tt_context_message(ctx), "cycle"));
    /* root with two children is re-rooted at a leaf, with a warning */
    int64_t two[] = {-1, 0, 0};
    double xyz3[] = {0, 0, 0, 1, 0, 0, -1, 0, 0};
    CHECK_OK(ctx, tt_tree_from_points(ctx, 3, xyz3, r4, two, NULL, &t));
    CHECK_EQ(tt_tree_segment_count(t), 1);
    CHECK_EQ(tt_tree_segments(t)[0].count, 3);
    CHECK_EQ(tt_warning_count(ctx), 1);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tree_to_points_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    /* the Y of tree_from_points_basic, children given before their parents */
    double xyz[] = {0, 2, 4, 0, 1, 3, 0, 0, 2, 0, 0, 1, 0, 0, 0, 0, -1, 3, 0, -2, 4};
    double r[] = {.5, .5, 1, 1, 1, .5, .4};
    int64_t par[] = {1, 2, 3, 4, -1, 2, 5};
    tt_tree *t = NULL, *back = NULL;
    CHECK_OK(ctx, tt_tree_from_points(ctx, 7, xyz, r, par, NULL, &t));
    size_t n = 99;
    double *p = NULL, *rr = NULL;
    int64_t *pp = NULL;
    CHECK_OK(ctx, tt_tree_to_points(ctx, t, &n, &p, &rr, &pp));
    CHECK_EQ(n, 7); /* the joint once */
    CHECK_EQ(pp[0], -1);
    for (size_t i = 1; i < n; i++)
        CHECK(pp[i] >= 0 && pp[i] < (int64_t)i); /* parents first */
    /* the point of radius 0.4 hangs on one of radius 0.5 whose parent is the joint */
    size_t tip = n;
    for (size_t i = 0; i < n; i++)
        if (rr[i] == 0.4)
            tip = i;
    CHECK(tip < n);
    CHECK_EQ(rr[pp[tip]], 0.5);
    CHECK_EQ(p[3 * tip + 1], -2.0);
    CHECK_OK(ctx, tt_tree_from_points(ctx, n, p, rr, pp, NULL, &back));
    CHECK_EQ(tt_tree_segment_count(back), tt_tree_segment_count(t));
    CHECK_EQ(tt_tree_section_count(back), tt_tree_section_count(t));
    const tt_section *a = tt_tree_sections(t), *b = tt_tree_sections(back);
    for (size_t i = 0; i < tt_tree_section_count(t); i++) {
        CHECK_EQ(a[i].r, b[i].r);
        CHECK_EQ(a[i].c[1], b[i].c[1]);
    }
    tt_free(ctx, p);
    tt_free(ctx, rr);
    tt_free(ctx, pp);
    tt_tree_destroy(back);
    /* an empty tree gives no points */
    tt_tree *e = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &e));
    CHECK_OK(ctx, tt_tree_to_points(ctx, e, &n, &p, &rr, &pp));
    CHECK(n == 0 && !p && !rr && !pp);
    tt_tree_destroy(e);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
