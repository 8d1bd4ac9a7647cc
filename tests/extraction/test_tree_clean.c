/* The cleaning of the tracked tree (extraction/src/tree_clean.c) on small
 * synthetic trees: spurs inside the tube go, a real branch stays, one-child
 * joints join, a wrong radius is voted away while a taper stays, of two
 * channels inside each other the wider stays, a root tip in the wall goes. */
#include "../../extraction/src/extract_internal.h"
#include "tt_test.h"

#include <string.h>

#define HMIN 1.0 /* the voxel size the cleaning is told (mm) */

/* A trunk along z from z0 to z1 (1 mm steps) at radius r(z) = r0 + slope z,
 * starting a new tree (parent -1) or continuing `parent`. */
static int32_t add_z(tt_context *ctx, tt_tree *t, int32_t parent, double z0, double z1, double r0,
                     double slope)
{
    tt_section s[256];
    size_t n = 0;
    for (double z = parent < 0 ? z0 : z0 + 1; z <= z1 + 1e-9 && n < 256; z += 1.0)
        s[n++] = (tt_section){{0, 0, z}, r0 + slope * z};
    int32_t idx = -1;
    if (tt_tree_add_segment(ctx, t, parent, n, s, &idx) != TT_OK)
        return -1;
    return idx;
}

/* A leaf from `parent`'s end along +x for len mm at radius r, at z. */
static int32_t add_x(tt_context *ctx, tt_tree *t, int32_t parent, double z, double len, double r,
                     double y)
{
    tt_section s[256];
    size_t n = 0;
    for (double x = 1; x <= len + 1e-9 && n < 256; x += 1.0)
        s[n++] = (tt_section){{x, y, z}, r};
    int32_t idx = -1;
    if (tt_tree_add_segment(ctx, t, parent, n, s, &idx) != TT_OK)
        return -1;
    return idx;
}

static tt_tree *clean(tt_context *ctx, const tt_tree *in, tt_clean_stats_ *cs)
{
    tt_tree *out = NULL;
    if (tt_tree_create(ctx, &out) != TT_OK || tt_tree_clean_(ctx, in, HMIN, out, cs) != TT_OK) {
        tt_tree_destroy(out);
        return NULL;
    }
    return out;
}

/* The section of t nearest to p. */
static const tt_section *nearest(const tt_tree *t, const double p[3])
{
    const tt_section *sc = tt_tree_sections(t), *best = sc;
    double bd = INFINITY;
    for (size_t k = 0; k < tt_tree_section_count(t); ++k) {
        double d = hypot(hypot(sc[k].c[0] - p[0], sc[k].c[1] - p[1]), sc[k].c[2] - p[2]);
        if (d < bd) {
            bd = d;
            best = &sc[k];
        }
    }
    return best;
}

/* A trunk of radius 10 along z with joints every 20 mm: two spurs that stay
 * inside it (5 mm along x at radius 3: the skeleton of a rough wall) and one
 * real branch (40 mm out, radius 3).  The spurs go, the trunk's one-child
 * joints join: trunk to the branch, trunk on, branch = 3 segments. */
TEST(tree_clean_removes_spurs_inside_the_tube)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t a = add_z(ctx, t, -1, 0, 20, 10, 0);
    int32_t b = add_z(ctx, t, a, 20, 40, 10, 0);
    CHECK(add_x(ctx, t, a, 20, 5, 3, 0) >= 0); /* spur */
    int32_t c = add_z(ctx, t, b, 40, 60, 10, 0);
    CHECK(add_x(ctx, t, b, 40, 40, 3, 0) >= 0); /* the real branch */
    CHECK(add_z(ctx, t, c, 60, 100, 10, 0) >= 0);
    CHECK(add_x(ctx, t, c, 60, 5, 3, 0) >= 0); /* spur */
    CHECK_EQ(tt_tree_segment_count(t), (size_t)7);
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    fprintf(stderr, "spurs: %zu -> %zu segments, %zu leaves swallowed, %zu chains joined\n",
            tt_tree_segment_count(t), tt_tree_segment_count(u), cs.leaves_swallowed,
            cs.chains_joined);
    CHECK_EQ(tt_tree_segment_count(u), (size_t)3);
    CHECK_EQ(cs.leaves_swallowed, (size_t)2);
    const double tip[3] = {40, 0, 40};
    const tt_section *x = nearest(u, tip);
    CHECK_MSG(fabs(x->c[0] - 40) < 1e-9 && fabs(x->r - 3) < 1e-9, "the branch's tip is at x %.1f, r %.2f",
              x->c[0], x->r);
    const tt_section *sc = tt_tree_sections(u);
    for (size_t k = 0; k < tt_tree_section_count(u); ++k) /* nothing left of the spurs */
        CHECK(!(sc[k].c[0] > 0.5 && fabs(sc[k].c[2] - 40) > 1e-9));
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* Radii: one tapering trunk (12 -> 7 mm over 100 mm) whose sections at z 50
 * and 51 read 4 mm (the lumen where the outer wall was not found): the
 * running median gives them the taper's radius back, and the taper itself,
 * the ends included, is kept. */
TEST(tree_clean_radius_median_keeps_a_taper_and_drops_a_wrong_radius)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section s[101];
    for (int k = 0; k <= 100; ++k)
        s[k] = (tt_section){{0, 0, k}, 12.0 - 0.05 * k};
    s[50].r = s[51].r = 4.0;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 101, s, NULL));
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    CHECK_EQ(tt_tree_section_count(u), (size_t)101);
    const tt_section *r = tt_tree_sections(u);
    fprintf(stderr, "radii: z 50 %.3f (taper 9.5), z 25 %.3f (10.75), z 0 %.3f (12), z 100 %.3f (7)\n",
            r[50].r, r[25].r, r[0].r, r[100].r);
    for (int k = 0; k <= 100; ++k)
        CHECK_MSG(fabs(r[k].r - (12.0 - 0.05 * k)) <= 0.02 * (12.0 - 0.05 * k) + 0.03,
                  "z %d: radius %.3f, the taper's %.3f", k, r[k].r, 12.0 - 0.05 * k);
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* Two channels from one joint, each inside the other's tube (radius 8 on
 * the axis and radius 7 half a millimetre off it): the thinner goes, the
 * wider stays (tested the other way round the wider would go). */
TEST(tree_clean_keeps_the_wider_of_two_channels)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t a = add_z(ctx, t, -1, 0, 30, 6, 0);
    CHECK(add_z(ctx, t, a, 30, 90, 8, 0) >= 0);
    tt_section s[60];
    for (int k = 0; k < 60; ++k)
        s[k] = (tt_section){{0.5, 0, 31 + k}, 7};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, a, 60, s, NULL));
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    const double mid[3] = {0, 0, 60};
    const tt_section *x = nearest(u, mid);
    fprintf(stderr, "channels: %zu segments, at z 60 radius %.2f at x %.2f\n",
            tt_tree_segment_count(u), x->r, x->c[0]);
    CHECK_EQ(tt_tree_segment_count(u), (size_t)1);
    CHECK(fabs(x->r - 8) < 1e-9 && fabs(x->c[0]) < 1e-9);
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A root that starts with the skeleton's tip in the wall (radius 0.75 for
 * 3 mm, then 10 mm) loses the sections whose balls lie inside a later
 * section's ball. */
TEST(tree_clean_trims_a_root_tip_inside_the_vessel)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section s[61];
    for (int k = 0; k <= 60; ++k)
        s[k] = (tt_section){{0, 0, k}, k < 3 ? 0.75 : k < 5 ? 5.0 : 10.0};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 61, s, NULL));
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    const tt_section *r = tt_tree_sections(u);
    fprintf(stderr, "root tip: %zu sections trimmed, starts at z %.1f radius %.2f\n",
            cs.sections_trimmed, r[0].c[2], r[0].r);
    CHECK(r[0].c[2] >= 3.0);
    CHECK(r[0].r >= 5.0);
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A thin channel (radius 3, 4 mm off the axis) inside a trunk of radius 10,
 * from a joint at z 20 to z 80, where two real branches leave it along +x
 * and -y (the true lumen of a dissection inside the aorta's outer wall, with
 * side branches off the true lumen): the channel goes, the branches leave
 * the trunk where they leave the trunk's tube (the trunk is split there):
 * trunk to the branches, trunk on, two branches = 4 segments.  (A channel
 * with one branch is joined with it into one leaf first, which lies only
 * partly inside the trunk and stays.) */
TEST(tree_clean_hands_a_channels_branch_to_the_trunk)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t a = add_z(ctx, t, -1, 0, 20, 10, 0);
    CHECK(add_z(ctx, t, a, 20, 100, 10, 0) >= 0);
    tt_section s[60];
    for (int k = 0; k < 60; ++k)
        s[k] = (tt_section){{4, 0, 21 + k}, 3};
    int32_t c = -1;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, a, 60, s, &c));
    for (int k = 0; k < 40; ++k)
        s[k] = (tt_section){{5 + k, 0, 80}, 2};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, c, 40, s, NULL));
    for (int k = 0; k < 40; ++k)
        s[k] = (tt_section){{4, -1 - k, 80}, 2};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, c, 40, s, NULL));
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    const double mid[3] = {4, 0, 50}, tip[3] = {44, 0, 80};
    const tt_section *m = nearest(u, mid), *x = nearest(u, tip);
    fprintf(stderr, "channel: %zu -> %zu segments, at z 50 the tree is at x %.1f r %.1f; "
            "branch tip x %.1f\n", tt_tree_segment_count(t), tt_tree_segment_count(u), m->c[0],
            m->r, x->c[0]);
    CHECK_EQ(tt_tree_segment_count(u), (size_t)4);
    CHECK(fabs(m->c[0]) < 1e-9 && fabs(m->r - 10) < 1e-9);
    CHECK(fabs(x->c[0] - 44) < 1e-9);
    const tt_segment *g = tt_tree_segments(u);
    const tt_section *sc = tt_tree_sections(u);
    for (size_t i = 0; i < tt_tree_segment_count(u); ++i)
        if (g[i].first_child < 0 && fabs(sc[g[i].first + g[i].count - 1].c[2] - 80) < 1e-9) {
            const tt_section *j = &sc[g[i].first], *f = j + 1; /* joint, first own */
            CHECK_MSG(fabs(j->c[0]) < 1e-9 && fabs(j->c[1]) < 1e-9 && fabs(j->c[2] - 80) < 1e-9,
                      "a branch leaves the trunk at (%.1f, %.1f, %.1f)", j->c[0], j->c[1], j->c[2]);
            CHECK_MSG(hypot(f->c[0], f->c[1]) > 10, "its first section (%.1f, %.1f) is inside "
                      "the trunk", f->c[0], f->c[1]);
        }
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A side branch whose first sections lie inside the trunk's lumen and carry
 * the trunk's radius (their rays crossed the trunk: 10 mm for the first 10
 * mm along +x, then its own 3 mm), off a trunk of radius 10 along z with a
 * joint at z 30: those sections take the branch's own radius, the trunk and
 * the branch stay.  Without it the running median keeps 10 mm there. */
TEST(tree_clean_side_branch_root_takes_its_own_radius)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t a = add_z(ctx, t, -1, 0, 30, 10, 0);
    CHECK(add_z(ctx, t, a, 30, 90, 10, 0) >= 0);
    tt_section s[40];
    for (int k = 0; k < 40; ++k)
        s[k] = (tt_section){{1 + k, 0, 30}, k < 10 ? 10.0 : 3.0};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, a, 40, s, NULL));
    tt_clean_stats_ cs;
    tt_tree *u = clean(ctx, t, &cs);
    CHECK(u != NULL);
    const double root[3] = {5, 0, 30}, tip[3] = {40, 0, 30}, trunk[3] = {0, 0, 60};
    const tt_section *x = nearest(u, root), *y = nearest(u, tip), *z = nearest(u, trunk);
    fprintf(stderr, "side root: %zu segments, %zu root sections remeasured; branch at x 5 r %.2f, "
            "tip r %.2f, trunk r %.2f\n", tt_tree_segment_count(u), cs.roots_remeasured, x->r,
            y->r, z->r);
    CHECK_EQ(tt_tree_segment_count(u), (size_t)3);
    CHECK_MSG(fabs(x->c[0] - 5) < 1e-9 && fabs(x->r - 3) < 0.3,
              "the branch's root at x %.1f has radius %.2f, its own is 3", x->c[0], x->r);
    CHECK(fabs(y->r - 3) < 1e-9 && fabs(z->r - 10) < 1e-9);
    tt_tree_destroy(u);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A trunk of radius 10 that goes on narrowing to 3.5 from the joint at z 30
 * (10 mm for its first 8 mm) beside a side branch of radius 3: the
 * continuation is the vessel going on, its root is not remeasured (no step
 * down to 3.5 at the joint), and a widening continuation
 * (radius 12) is left as it is. */
TEST(tree_clean_continuation_root_keeps_its_radii)
{
    for (int widen = 0; widen < 2; ++widen) {
        tt_context *ctx = tt_context_create(NULL);
        tt_tree *t = NULL;
        CHECK_OK(ctx, tt_tree_create(ctx, &t));
        int32_t a = add_z(ctx, t, -1, 0, 30, 10, 0);
        const double rc = widen ? 12.0 : 3.5;
        tt_section s[60];
        for (int k = 0; k < 60; ++k)
            s[k] = (tt_section){{0, 0, 31 + k}, k < 8 ? fmax(10.0, rc) : rc};
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, a, 60, s, NULL));
        CHECK(add_x(ctx, t, a, 30, 40, 3, 0) >= 0);
        tt_clean_stats_ cs;
        tt_tree *u = clean(ctx, t, &cs);
        CHECK(u != NULL);
        const tt_section *sc = tt_tree_sections(u);
        double prev = 10.0, at31 = 0;
        for (size_t k = 0; k < tt_tree_section_count(u); ++k) {
            if (fabs(sc[k].c[0]) > 1e-9 || sc[k].c[2] < 30.5)
                continue;
            if (fabs(sc[k].c[2] - 31) < 1e-9)
                at31 = sc[k].r;
            if (!widen)
                CHECK_MSG(sc[k].r <= prev + 1e-9 && sc[k].r >= rc - 1e-9,
                          "z %.0f: radius %.2f after %.2f", sc[k].c[2], sc[k].r, prev);
            else
                CHECK_MSG(fabs(sc[k].r - rc) < 1e-9, "z %.0f: radius %.2f", sc[k].c[2], sc[k].r);
            prev = sc[k].r;
        }
        fprintf(stderr, "continuation (%s): radius at z 31 %.2f, at z 90 %.2f\n",
                widen ? "widening" : "narrowing", at31, prev);
        if (!widen)
            CHECK_MSG(at31 > 9.0, "the continuation starts at %.2f, not its tracked 10", at31);
        tt_tree_destroy(u);
        tt_tree_destroy(t);
        tt_context_destroy(ctx);
    }
    return 0;
}
