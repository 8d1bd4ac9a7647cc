/* tt_prepare_with_target: the fit target is the cleaned input (dense, joint
 * sections not skipped), every segment of it, whatever the prepared tree kept. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../prepare_fixture.h"

#include <string.h>

#define PI 3.14159265358979323846

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* A root along +z (61 sections, 0.5 mm apart, radius rp) and children along
 * the unit directions d[k] from its end (n[k] sections 0.5 mm apart after the
 * joint, radius rc[k]). */
static tt_tree *fan(tt_context *ctx, double rp, int nk, const double (*d)[3], const int *n,
                    const double *rc)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    tt_section s[61];
    for (int i = 0; i <= 60; i++)
        s[i] = (tt_section){{0, 0, 0.5 * i}, rp};
    int32_t root;
    if (tt_tree_add_segment(ctx, t, -1, 61, s, &root)) {
        tt_tree_destroy(t);
        return NULL;
    }
    for (int k = 0; k < nk; k++) {
        for (int i = 1; i <= n[k]; i++)
            s[i - 1] = (tt_section){{d[k][0] * 0.5 * i, d[k][1] * 0.5 * i, 30 + d[k][2] * 0.5 * i},
                                    rc[k]};
        if (tt_tree_add_segment(ctx, t, root, (size_t)n[k], s, NULL)) {
            tt_tree_destroy(t);
            return NULL;
        }
    }
    return t;
}

/* A dense, noise-free Y: the target holds every input section, where it was
 * farther than 1.5 mm from the joint (straight lines: the light smoothing
 * moves only the children's first two sections, at the kink; without
 * smoothing none), the children start at the joint with their first input
 * section right after it (not skipped),
 * while the prepared tree is down-sampled and skips child sections at the
 * joint.  Without a target pointer tt_prepare_with_target is tt_prepare. */
TEST(prepare_fit_target_is_the_cleaned_input)
{
    tt_context *ctx = tt_context_create(NULL);
    const double a = 30 * PI / 180;
    const double d[2][3] = {{sin(a), 0, cos(a)}, {-sin(a), 0, cos(a)}};
    const int n[2] = {60, 60};
    const double rc[2] = {1.5, 1.5};
    tt_tree *t = fan(ctx, 2, 2, d, n, rc), *p = NULL, *f = NULL, *p0 = NULL;
    CHECK(t);
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare_with_target(ctx, t, NULL, &p, &f, &st));
    CHECK(p && f);
    CHECK_EQ(tt_tree_segment_count(f), 3);
    CHECK_EQ(tt_tree_section_count(f), tt_tree_section_count(t));
    CHECK(tt_tree_section_count(p) < tt_tree_section_count(f) / 3);
    CHECK(st.child_sections_skipped > 0);
    const tt_section *in = tt_tree_sections(t), *fs = tt_tree_sections(f);
    const double joint[3] = {0, 0, 30};
    size_t moved = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); i++) {
        int same = dist3(in[i].c, fs[i].c) < 1e-9 && fabs(in[i].r - fs[i].r) < 1e-9;
        CHECK_MSG(same || dist3(in[i].c, joint) < 1.5, "section %zu moved", i);
        moved += !same;
    }
    CHECK(moved > 0 && moved <= 4);
    tt_prepare_options o;
    tt_prepare_options_default(&o);
    o.smoothing = 0;
    tt_tree *f1 = NULL;
    CHECK_OK(ctx, tt_prepare_with_target(ctx, t, &o, &p0, &f1, NULL));
    CHECK_EQ(tt_tree_section_count(f1), tt_tree_section_count(t));
    for (size_t i = 0; i < tt_tree_section_count(t); i++)
        CHECK(dist3(in[i].c, tt_tree_sections(f1)[i].c) == 0 && in[i].r == tt_tree_sections(f1)[i].r);
    tt_tree_destroy(p0);
    tt_tree_destroy(f1);
    p0 = NULL;
    /* each child: the joint, then its first input section 0.5 mm out */
    const tt_segment *g = tt_tree_segments(f);
    for (int k = 1; k <= 2; k++) {
        CHECK_EQ(g[k].parent, 0);
        CHECK_NEAR(dist3(fs[g[k].first].c, fs[g[0].first + g[0].count - 1].c), 0, 1e-12);
        CHECK_NEAR(dist3(fs[g[k].first].c, fs[g[k].first + 1].c), 0.5, 1e-9);
    }
    /* the prepared tree's first child section after the joint is farther */
    const tt_segment *pg = tt_tree_segments(p);
    const tt_section *ps = tt_tree_sections(p);
    CHECK(dist3(ps[pg[1].first].c, ps[pg[1].first + 1].c) > 1.0);
    /* NULL target: the same prepared tree */
    CHECK_OK(ctx, tt_prepare_with_target(ctx, t, NULL, &p0, NULL, NULL));
    CHECK_EQ(tt_tree_section_count(p0), tt_tree_section_count(p));
    for (size_t i = 0; i < tt_tree_section_count(p); i++)
        CHECK(dist3(tt_tree_sections(p0)[i].c, ps[i].c) == 0);
    tt_tree_destroy(p0);
    tt_tree_destroy(p);
    tt_tree_destroy(f);
    /* refused options: both outputs NULL */
    tt_prepare_options_default(&o);
    o.clearance = 0;
    CHECK_EQ(tt_prepare_with_target(ctx, t, &o, &p, &f, NULL), TT_ERR_INVALID);
    CHECK(p == NULL && f == NULL);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A short leaf inside its joint's clearance is dropped by preparation and
 * the joint left with one child is joined into one segment; the target still
 * holds the leaf (it is a bump on the parent's wall in the input's union of
 * round cones, which the fit should keep), as the input gives it. */
TEST(prepare_fit_target_keeps_removed_leaves)
{
    tt_context *ctx = tt_context_create(NULL);
    const double d[2][3] = {{0, 0, 1}, {1, 0, 0}};
    const int n[2] = {40, 3}; /* the side leaf: 1.5 mm, inside 1.25 x 2 mm */
    const double rc[2] = {2, 1};
    tt_tree *t = fan(ctx, 2, 2, d, n, rc), *p = NULL, *f = NULL;
    CHECK(t);
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare_with_target(ctx, t, NULL, &p, &f, &st));
    CHECK_EQ(st.short_leaves_removed, 1);
    CHECK_EQ(tt_tree_segment_count(p), 1);
    CHECK_EQ(tt_tree_segment_count(f), 3);
    CHECK_EQ(tt_tree_section_count(f), tt_tree_section_count(t));
    const tt_section *fs = tt_tree_sections(f);
    double reach = 0;
    for (size_t i = 0; i < tt_tree_section_count(f); i++)
        reach = fmax(reach, fs[i].c[0]);
    CHECK_NEAR(reach, 1.5, 1e-9); /* the dropped leaf's end */
    tt_tree_destroy(p);
    tt_tree_destroy(f);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* The end node of every segment of `t` is the end node of a segment of f. */
static int ends_found(const tt_tree *t, const tt_tree *f)
{
    const tt_segment *tg = tt_tree_segments(t), *fg = tt_tree_segments(f);
    const tt_section *ts = tt_tree_sections(t), *fs = tt_tree_sections(f);
    for (size_t i = 0; i < tt_tree_segment_count(t); i++) {
        const tt_section *e = &ts[tg[i].first + tg[i].count - 1];
        int found = 0;
        for (size_t j = 0; j < tt_tree_segment_count(f) && !found; j++)
            found = dist3(e->c, fs[fg[j].first + fg[j].count - 1].c) < 1e-9 * e->r;
        if (!found)
            return 0;
    }
    return 1;
}

/* Random trees of the guarantee's family (preparation drops leaves, merges
 * joints, re-attaches siblings, verification widens joints and removes
 * subtrees): the target has every input segment with its end node and
 * every input section (these trees have no duplicates or spikes), whatever
 * the prepared tree kept. */
TEST(prepare_fit_target_has_the_input_topology)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t used = 0, removed = 0, merged = 0;
    for (uint64_t seed = 1; used < 30 && seed <= 300; seed++) {
        tt_tree *t = guarantee_tree(ctx, seed), *p = NULL, *f = NULL;
        if (!t)
            continue;
        used++;
        tt_prepare_stats st;
        CHECK_OK(ctx, tt_prepare_with_target(ctx, t, NULL, &p, &f, &st));
        removed += st.branches_removed + st.short_leaves_removed;
        merged += st.joints_merged;
        CHECK_EQ(tt_tree_segment_count(f), tt_tree_segment_count(t));
        CHECK_EQ(tt_tree_section_count(f), tt_tree_section_count(t));
        CHECK_MSG(ends_found(t, f), "seed %u: an input segment's end is not in the target",
                  (unsigned)seed);
        tt_tree_destroy(p);
        tt_tree_destroy(f);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("%zu trees; %zu branches and leaves removed, %zu joints merged\n", used, removed, merged);
    CHECK_EQ(used, 30);
    CHECK(removed > 0 && merged > 0);
    tt_context_destroy(ctx);
    return 0;
}
