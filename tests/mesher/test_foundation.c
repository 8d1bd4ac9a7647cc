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
