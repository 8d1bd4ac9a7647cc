/* Preparation keeps main vessels (issue 15): no root, no segment holding
 * the seed (keep_point), no branch of >= keep_radius_mm or >= keep_ratio x
 * its parent is removed, by verification or by the short-leaf rule; pairs
 * left at such joints are reported instead.  The joints are crowded stars
 * (tests/joint_fixture.h) the clean-by-removal policy (the code before
 * issue 15) cuts a child from. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../joint_fixture.h"
#include "../prepare_fixture.h"

#include <string.h>


/* Children of the input's root (segments 1..) whose end is a leaf end of p. */
static int kept_children(const tt_tree *in, const tt_tree *p, int *which)
{
    int k = 0;
    for (size_t i = 1; i < tt_tree_segment_count(in); i++) {
        const tt_segment *g = &tt_tree_segments(in)[i];
        const double *e = tt_tree_sections(in)[g->first + g->count - 1].c;
        which[i] = 0;
        for (size_t j = 0; j < tt_tree_segment_count(p); j++) {
            const tt_segment *h = &tt_tree_segments(p)[j];
            const double *f = tt_tree_sections(p)[h->first + h->count - 1].c;
            if (h->first_child < 0 && fabs(e[0] - f[0]) + fabs(e[1] - f[1]) + fabs(e[2] - f[2]) < 1e-6) {
                which[i] = 1;
                k++;
                break;
            }
        }
    }
    return k;
}

static size_t warnings_with(tt_context *ctx, const char *what)
{
    size_t n = 0;
    for (size_t i = 0; i < tt_warning_count(ctx); i++)
        n += strstr(tt_warning(ctx, i), what) != NULL;
    return n;
}

/* Stars of parent radius 3 whose children are main vessels (>= 2 mm or
 * >= 1.5 = 0.5 x 3) and meet the preconditions; removal cuts a child of
 * each (checked below, so the cases stay ones the old code deleted). */
TEST(prepare_keeps_main_vessels_at_crowded_joints)
{
    static const struct { int nk, a; double rc; uint64_t seed; } cs[] = {
        {4, 90, 2.7, 9094}, {4, 90, 3.0, 9104}, {4, 80, 3.0, 8104},
        {5, 90, 1.8, 9065}, {6, 90, 1.8, 9002}, {6, 90, 2.0, 9005},
    };
    tt_context *ctx = tt_context_create(NULL);
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++) {
        tt_tree *t = jittered_star(ctx, cs[c].a, cs[c].nk, 3.0, cs[c].rc, cs[c].seed), *p, *q;
        CHECK(t);
        CHECK_EQ(tt_prepare_precondition_violations(ctx, t, 1.25, 4.0), 0);
        int which[8];
        tt_prepare_options o;
        tt_prepare_options_default(&o);
        removal_policy(&o);
        tt_prepare_stats st;
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &q, &st));
        CHECK_MSG(st.branches_removed > 0 && kept_children(t, q, which) < cs[c].nk,
                  "case %zu: removal no longer cuts a child", c);
        const size_t cut = st.branches_removed;
        tt_clear_warnings(ctx);
        CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
        CHECK_EQ(st.branches_removed, 0);
        CHECK_EQ(st.short_leaves_removed, 0);
        CHECK_MSG(kept_children(t, p, which) == cs[c].nk, "case %zu: a main vessel removed", c);
        /* what is left is reported: the stats, one warning per kept branch */
        CHECK(st.kept_pairs_left <= st.self_intersections_left);
        if (st.self_intersections_left) {
            CHECK(st.kept_pairs_left > 0 && st.branches_kept > 0);
            CHECK_EQ(warnings_with(ctx, "prepare: kept the"), st.branches_kept);
        }
        printf("star %d x %.1f mm at %d deg: all kept, %zu pairs left (%zu branches reported), "
               "%zu thinning steps; removal: %zu removed\n", cs[c].nk, cs[c].rc, cs[c].a,
               st.self_intersections_left, st.branches_kept, st.radii_lowered, cut);
        tt_clear_warnings(ctx);
        tt_tree_destroy(p);
        tt_tree_destroy(q);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}

/* The seed's segment: a thin child (0.45 x the parent, < 2 mm) the removal
 * policy cuts stays when keep_point lies in it. */
TEST(prepare_keeps_the_seed_segment)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = jittered_star(ctx, 30, 6, 3.0, 1.5, 3066);
    CHECK(t);
    tt_prepare_options o;
    tt_prepare_options_default(&o);
    int which[8], cut = 0;
    tt_tree *p;
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
    kept_children(t, p, which);
    tt_tree_destroy(p);
    for (int i = 1; i <= 6; i++) {
        if (which[i])
            continue;
        cut++;
        const tt_segment *g = &tt_tree_segments(t)[i];
        const tt_section *m = &tt_tree_sections(t)[g->first + g->count / 2];
        CHECK(m->r < 2 && m->r < 0.5 * 3.0);
        o.has_keep_point = 1;
        memcpy(o.keep_point, m->c, sizeof o.keep_point);
        int w2[8];
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
        kept_children(t, p, w2);
        CHECK_MSG(w2[i], "child %d holds the seed and was removed", i);
        tt_tree_destroy(p);
        o.has_keep_point = 0;
    }
    CHECK_MSG(cut > 0, "no thin child is cut: the case no longer tests the seed");
    tt_clear_warnings(ctx);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* With --verify-rounds 0 the short-leaf rule removed branches too (a leaf
 * that never leaves its joint's clearance): a main vessel's short leaf now
 * stays; a thin one, or a stub inside the parent, still goes, named. */
TEST(prepare_short_leaf_rule_keeps_main_vessels)
{
    tt_context *ctx = tt_context_create(NULL);
    const double rcs[3] = {2.5, 0.8, 2.5};
    const int len[3] = {9, 5, 5}; /* sections of 0.5 mm: 4.5 mm, 2.5 mm, 2.5 mm (a stub) */
    for (int c = 0; c < 3; c++) {
        tt_tree *t, *p;
        CHECK_OK(ctx, tt_tree_create(ctx, &t));
        tt_section s[61];
        for (int i = 0; i <= 60; i++)
            s[i] = (tt_section){{0, 0, 0.5 * i}, 3};
        int32_t root;
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 61, s, &root));
        for (int i = 1; i <= 60; i++)
            s[i - 1] = (tt_section){{0, 0, 30 + 0.5 * i}, 3};
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 60, s, NULL));
        for (int i = 1; i <= len[c]; i++)
            s[i - 1] = (tt_section){{0.5 * i, 0, 30}, rcs[c]};
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, (size_t)len[c], s, NULL));
        tt_prepare_options o;
        tt_prepare_options_default(&o);
        o.verify_rounds = 0;
        removal_policy(&o);
        tt_prepare_stats st;
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
        CHECK_EQ(st.short_leaves_removed, 1); /* the old rule */
        tt_tree_destroy(p);
        tt_clear_warnings(ctx);
        tt_prepare_options_default(&o);
        o.verify_rounds = 0;
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
        CHECK_EQ(st.short_leaves_removed, c == 0 ? 0 : 1);
        CHECK_EQ(tt_tree_segment_count(p), c == 0 ? 3 : 1);
        CHECK_EQ(warnings_with(ctx, "removed the short leaf"), c == 0 ? 0 : 1);
        tt_clear_warnings(ctx);
        tt_tree_destroy(p);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}

/* The rule's numbers are options, checked. */
TEST(prepare_keep_options_refused_out_of_range)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = star(ctx, 45, 2, 2, 1);
    CHECK(t);
    tt_prepare_options o;
    tt_tree *p = NULL;
    tt_prepare_options_default(&o);
    o.keep_ratio = -1;
    CHECK_EQ(tt_prepare(ctx, t, &o, &p, NULL), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "keep_ratio"));
    tt_prepare_options_default(&o);
    o.keep_radius_tolerance = 0.9;
    CHECK_EQ(tt_prepare(ctx, t, &o, &p, NULL), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "keep_radius_tolerance"));
    CHECK(p == NULL);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
