/* tt_prepare: down-sampling, each repair, clean joints and bends. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../../mesher/src/ideal_internal.h"
#include "../../mesher/src/selfint.h"
#include "../prepare_fixture.h"

#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* straight dense polyline from a along d, n points, step h, radius r */
static void line(tt_section *s, int n, const double a[3], const double d[3], double h, double r)
{
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            s[i].c[k] = a[k] + d[k] * h * i;
        s[i].r = r;
    }
}

TEST(prepare_downsamples_by_diameter)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t, *p;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section s[101];
    double a[3] = {0, 0, 0}, d[3] = {0, 0, 1};
    line(s, 101, a, d, 0.2, 1.0); /* 20 mm long, r = 1: 10 diameters */
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 101, s, NULL));
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
    CHECK_EQ(tt_tree_section_count(p), 11);
    const tt_section *q = tt_tree_sections(p);
    CHECK_NEAR(q[0].c[2], 0, 1e-12);
    CHECK_NEAR(q[10].c[2], 20, 1e-12);
    for (int i = 1; i <= 10; i++)
        CHECK_NEAR(q[i].c[2] - q[i - 1].c[2], 2.0, 1e-9);
    tt_tree_destroy(p);
    /* spacing factor 0.5: twice as many */
    tt_prepare_options o;
    tt_prepare_options_default(&o);
    o.spacing_factor = 0.5;
    CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
    CHECK_EQ(tt_tree_section_count(p), 21);
    tt_tree_destroy(p);
    /* out of range options are refused, naming the option */
    o.spacing_factor = 0;
    CHECK_EQ(tt_prepare(ctx, t, &o, &p, &st), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "spacing_factor"));
    CHECK(p == NULL);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(prepare_repairs_degenerate_points)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t, *p;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    /* sparse (no smoothing) line along x with: a duplicate, a zero-length
     * slab, a 180-degree spike and a radius jump */
    tt_section s[] = {
        {{0, 0, 0}, 1},   {{3, 0, 0}, 1},    {{3, 0, 0}, 1},   /* duplicate */
        {{6, 0, 0}, 1},   {{6, 1e-5, 0}, 1}, /* zero-length */
        {{9, 0, 0}, 1},   {{5, 0.2, 0}, 1},  /* spike back */
        {{12, 0, 0}, 1},  {{15, 0, 0}, 6},   /* radius jump */
        {{18, 0, 0}, 1},  {{21, 0, 0}, 1},
    };
    size_t n = sizeof s / sizeof s[0];
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, n, s, NULL));
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
    CHECK_EQ(st.duplicate_points, 1);
    CHECK_EQ(st.zero_length_slabs, 1);
    CHECK_EQ(st.sharp_turns, 1);
    CHECK(st.radius_jumps >= 1);
    CHECK(tt_warning_count(ctx) >= 3);
    const tt_section *q = tt_tree_sections(p);
    size_t m = tt_tree_section_count(p);
    for (size_t i = 0; i + 1 < m; i++) {
        CHECK(q[i + 1].c[0] > q[i].c[0] + 0.5);             /* monotone: no spike left */
        CHECK(fabs(q[i + 1].r - q[i].r) <= 0.5 * (q[i + 1].c[0] - q[i].c[0]) + 1e-9); /* slope */
        CHECK(q[i].r <= 6);
    }
    CHECK_NEAR(q[m - 1].c[0], 21, 1e-12);
    tt_tree_destroy(p);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* parent along +z to (0,0,10); nk children at angle a (deg) spread around z */
static tt_tree *star(tt_context *ctx, double a_deg, int nk, double rc)
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    tt_section s[64];
    double o[3] = {0, 0, 0}, z[3] = {0, 0, 1};
    line(s, 21, o, z, 0.5, 1.0);
    int32_t root;
    if (tt_tree_add_segment(ctx, t, -1, 21, s, &root))
        return NULL;
    double a = a_deg * PI / 180;
    for (int k = 0; k < nk; k++) {
        double phi = 2 * PI * k / nk;
        double d[3] = {sin(a) * cos(phi), sin(a) * sin(phi), cos(a)};
        double j[3] = {d[0] * 0.5, d[1] * 0.5, 10 + d[2] * 0.5};
        line(s, 24, j, d, 0.5, rc);
        if (tt_tree_add_segment(ctx, t, root, 24, s, NULL))
            return NULL;
    }
    return t;
}

static size_t tile_selfint(tt_context *ctx, const tt_tree *t, int *ok)
{
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_options to;
    tt_tile_options_default(&to);
    size_t n = 0;
    *ok = !tt_tile(ctx, t, &to, &m, NULL) && !tt_mesh_self_intersections_(ctx, &m, &n);
    tt_mesh_free(&m);
    return n;
}

TEST(prepare_joint_sections_clear_parent_and_siblings)
{
    tt_context *ctx = tt_context_create(NULL);
    const double cases[][3] = {{30, 2, 1}, {30, 3, 1}, {90, 4, 1}, {120, 3, 1}, {150, 2, 1},
                               {90, 6, 1}, {150, 6, 1}, {60, 2, 0.4}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        tt_tree *t = star(ctx, cases[c][0], (int)cases[c][1], cases[c][2]), *p;
        CHECK(t);
        int ok;
        size_t raw = tile_selfint(ctx, t, &ok);
        CHECK(ok);
        CHECK_MSG(raw > 0, "case %zu: the raw star should self-intersect", c);
        tt_prepare_stats st;
        CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
        CHECK(st.child_sections_skipped > 0);
        /* every child's first kept section: its ball (1.25 r) is clear of the
         * parent's round cones and of the other children's */
        const tt_segment *g = tt_tree_segments(p);
        const tt_section *q = tt_tree_sections(p);
        CHECK_EQ(tt_tree_segment_count(p), 1 + (size_t)cases[c][1]);
        /* the host (straightest) child, if any: the one whose first section is nearest J */
        size_t host = 0;
        if (cases[c][0] < 60) {
            double best = INFINITY;
            for (size_t a = 1; a < tt_tree_segment_count(p); a++) {
                double d = dist3(q[g[a].first + 1].c, q[g[a].first].c);
                if (d < best) { best = d; host = a; }
            }
        }
        for (size_t a = 1; a < tt_tree_segment_count(p); a++) {
            const tt_section *x = &q[g[a].first + 1];
            if (a == host)
                continue; /* the straightest hosts its siblings: its first slab ends
                             before theirs start (checked by the self-intersection
                             count below) */
            for (size_t b = 0; b < tt_tree_segment_count(p); b++) {
                if (b == a || (b == 0 && cases[c][0] < 60))
                    continue; /* the straightest continues the parent through J */
                const tt_segment *h = &g[b];
                for (uint32_t i = 0; i + 1 < h->count; i++) {
                    double dd = tt_round_cone_distance_(q[h->first + i].c, q[h->first + i].r,
                                                        q[h->first + i + 1].c, q[h->first + i + 1].r, x->c);
                    CHECK_MSG(dd >= 1.25 * x->r - 1e-6,
                              "case %zu: child %zu section 1 is %g from segment %zu", c, a, dd, b);
                }
            }
        }
        size_t n = tile_selfint(ctx, p, &ok);
        CHECK(ok);
        CHECK_MSG(n == 0, "case %zu (%g deg, %g children, r %g): %zu self-intersections", c,
                  cases[c][0], cases[c][1], cases[c][2], n);
        tt_tree_destroy(p);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}

TEST(prepare_merges_close_joints_and_drops_stubs)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t, *p;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section s[64];
    double o[3] = {0, 0, 0}, z[3] = {0, 0, 1};
    line(s, 21, o, z, 0.5, 1.0);
    int32_t root, mid;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 21, s, &root));
    /* a 0.4 mm segment (r = 1) to a second joint: the two joints are one */
    double dx[3] = {1, 0, 0}, dy[3] = {0, 1, 0};
    tt_section m1 = {{0, 0, 10.4}, 1};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 1, &m1, &mid));
    double j1[3] = {0.5, 0, 10}, j2[3] = {-0.5, 0, 10.4}, j3[3] = {0, 0.5, 10.4}, mx[3] = {-1, 0, 0};
    line(s, 20, j1, dx, 0.5, 0.8);
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 20, s, NULL));
    line(s, 20, j2, mx, 0.5, 0.8);
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, mid, 20, s, NULL));
    line(s, 20, j3, dy, 0.5, 0.8);
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, mid, 20, s, NULL));
    /* and a stub: a 0.5 mm leaf at the first joint (inside the parent) */
    tt_section stub = {{0, -0.5, 9.8}, 0.6};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 1, &stub, NULL));
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
    CHECK_EQ(st.joints_merged, 1);
    CHECK_EQ(st.short_leaves_removed, 1);
    /* one joint with three children: +x, -x, +y */
    CHECK_EQ(tt_tree_segment_count(p), 4);
    const tt_segment *g = tt_tree_segments(p);
    for (size_t i = 1; i < 4; i++)
        CHECK_EQ(g[i].parent, 0);
    int ok;
    CHECK_EQ(tile_selfint(ctx, p, &ok), 0);
    CHECK(ok);
    tt_tree_destroy(p);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(prepare_tight_bend_sections_do_not_cross)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t, *p;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    /* straight, a 180-degree bend of centreline radius 1.5 with r = 2 (tighter
     * than the radius), straight back: dense, like tracker output */
    tt_section s[400];
    int n = 0;
    for (int i = 0; i < 50; i++, n++)
        s[n] = (tt_section){{-10 + 0.2 * i, 1.5, 0}, 2};
    for (int i = 0; i <= 60; i++, n++) {
        double a = PI / 2 - PI * i / 60.0;
        s[n] = (tt_section){{1.5 * cos(a), 1.5 * sin(a), 0}, 2};
    }
    for (int i = 1; i <= 50; i++, n++)
        s[n] = (tt_section){{-0.2 * i, -1.5, 0}, 2};
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, (size_t)n, s, NULL));
    int ok;
    size_t raw = tile_selfint(ctx, t, &ok);
    CHECK(ok && raw > 0);
    tt_prepare_stats st;
    CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, &st));
    CHECK(st.crossing_sections_removed > 0);
    CHECK_EQ(st.crossing_unresolved, 0);
    /* consecutive discs (1.25 r) on the right side of each other's planes */
    const tt_section *q = tt_tree_sections(p);
    size_t m = tt_tree_section_count(p);
    for (size_t i = 0; i + 1 < m; i++) {
        double nrm[2][3];
        for (int h = 0; h < 2; h++) {
            size_t k = i + (size_t)h;
            double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
            if (k > 0)
                for (int c = 0; c < 3; c++) a[c] = (q[k].c[c] - q[k - 1].c[c]) / dist3(q[k].c, q[k - 1].c);
            if (k + 1 < m)
                for (int c = 0; c < 3; c++) b[c] = (q[k + 1].c[c] - q[k].c[c]) / dist3(q[k + 1].c, q[k].c);
            double l = 0;
            for (int c = 0; c < 3; c++) { nrm[h][c] = a[c] + b[c]; l += nrm[h][c] * nrm[h][c]; }
            for (int c = 0; c < 3; c++) nrm[h][c] /= sqrt(l);
        }
        double e[3], cs = 0, f = 0, bk = 0;
        for (int c = 0; c < 3; c++) {
            e[c] = q[i + 1].c[c] - q[i].c[c];
            cs += nrm[0][c] * nrm[1][c];
            f += nrm[0][c] * e[c];
            bk += nrm[1][c] * e[c];
        }
        double sn = sqrt(fmax(0, 1 - cs * cs));
        CHECK_MSG(f - 1.25 * q[i + 1].r * sn > 0 && bk - 1.25 * q[i].r * sn > 0, "sections %zu, %zu cross", i, i + 1);
    }
    CHECK_EQ(tile_selfint(ctx, p, &ok), 0);
    CHECK(ok);
    tt_tree_destroy(p);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* The stress trees: seeded random trees of 200 slabs, branch angles up to
 * 150 degrees, up to 6 children, bends of up to 25 degrees per slab. */
static tt_status stress_tree(tt_context *ctx, uint64_t seed, tt_tree **t)
{
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = seed;
    ro.target_slabs = 200;
    ro.max_children = 6;
    ro.max_branch_angle_deg = 150;
    ro.curvature_deg = 25;
    return tt_tree_random(ctx, &ro, t);
}

/* Seeded random trees (branch angles up to 150 degrees, up to 6 children,
 * bends of up to 25 degrees per slab) of 200 slabs, most of which break the
 * preconditions (tt_tree_random lets branches cross away from any joint):
 * preparation must remove most of the self-intersections the raw trees tile
 * into, and keep the surface one 2-manifold per tree.  Measured: raw 1426,
 * prepared 0 face pairs over the 6 seeds (before verification: 251; with
 * verification of the joints only: 24, all tube/tube crossings away from
 * joints in seed 5, which verification now ends by removing the smaller
 * crossing subtree).  The bound: at most a twentieth of the raw count, and
 * no seed worse than 30 pairs.  (The zero on trees that meet the
 * preconditions: prepare_random_trees_clean_at_level0.) */
TEST(prepare_random_trees_fewer_self_intersections)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t raw_total = 0, prep_total = 0;
    for (uint64_t seed = 1; seed <= 6; seed++) {
        tt_tree *t, *p;
        CHECK_OK(ctx, stress_tree(ctx, seed, &t));
        int ok;
        raw_total += tile_selfint(ctx, t, &ok);
        CHECK(ok);
        tt_prepare_stats st;
        tt_prepare_options ro;
        tt_prepare_options_default(&ro);
        removal_policy(&ro);
        CHECK_OK(ctx, tt_prepare(ctx, t, &ro, &p, &st));
        tt_mesh m;
        tt_mesh_init(&m);
        tt_tile_options to;
        tt_tile_options_default(&to);
        CHECK_OK(ctx, tt_tile(ctx, p, &to, &m, NULL));
        tt_check_options co = {1};
        tt_mesh_report rep;
        CHECK_OK(ctx, tt_mesh_check(ctx, &m, &co, &rep));
        CHECK(rep.manifold && rep.oriented);
        CHECK_EQ(rep.components, tt_tree_component_count(p));
        prep_total += rep.self_intersections;
        CHECK_MSG(rep.self_intersections <= 30, "seed %u: %zu intersecting pairs after preparation",
                  (unsigned)seed, rep.self_intersections);
        tt_mesh_free(&m);
        tt_tree_destroy(p);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("self-intersecting face pairs: raw %zu, prepared %zu\n", raw_total, prep_total);
    CHECK(raw_total > 0);
    CHECK_MSG(prep_total * 20 <= raw_total, "prepared %zu vs raw %zu", prep_total, raw_total);
    tt_context_destroy(ctx);
    return 0;
}

/* A straight main vessel (r 2) with one side branch at a shallow angle: the
 * main vessel's first slab after the joint must not reach past the branch's
 * first section (else the branch's first slab folds back). */
TEST(prepare_shallow_side_branches_tile_clean)
{
    tt_context *ctx = tt_context_create(NULL);
    const double angles[] = {20, 45}, radii[] = {0.5, 1, 1.5};
    for (int ia = 0; ia < 2; ia++)
        for (int ir = 0; ir < 3; ir++) {
            double a = angles[ia] * PI / 180;
            tt_tree *t, *p;
            CHECK_OK(ctx, tt_tree_create(ctx, &t));
            tt_section s[61];
            for (int i = 0; i <= 60; i++)
                s[i] = (tt_section){{0, 0, 0.5 * i}, 2};
            int32_t root;
            CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 61, s, &root));
            for (int i = 1; i <= 60; i++)
                s[i - 1] = (tt_section){{0, 0, 30 + 0.5 * i}, 2};
            CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 60, s, NULL));
            for (int i = 1; i <= 60; i++)
                s[i - 1] = (tt_section){{sin(a) * 0.5 * i, 0, 30 + cos(a) * 0.5 * i}, radii[ir]};
            CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 60, s, NULL));
            CHECK_OK(ctx, tt_prepare(ctx, t, NULL, &p, NULL));
            int ok;
            size_t n = tile_selfint(ctx, p, &ok);
            CHECK(ok);
            CHECK_MSG(n == 0, "side branch at %g deg, r %g: %zu self-intersections", angles[ia], radii[ir], n);
            tt_tree_destroy(p);
            tt_tree_destroy(t);
        }
    tt_context_destroy(ctx);
    return 0;
}

/* The target of issue 3 at level 0: 200 random trees that meet the
 * preconditions tile with no intersecting face pair after preparation.  The
 * same trees prepared without verification (the geometric rules only) must
 * leave pairs in some of them: the verification is what makes the zero. */
TEST(prepare_random_trees_clean_at_level0)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t used = 0, dirty_unverified = 0, jumps = 0, removed = 0, leaves_lost = 0;
    for (uint64_t seed = 1; used < 200 && seed <= 2000; seed++) {
        tt_tree *t = guarantee_tree(ctx, seed), *p, *p0;
        if (!t)
            continue;
        used++;
        tt_prepare_stats st, st0;
        tt_prepare_options ro;
        tt_prepare_options_default(&ro);
        removal_policy(&ro);
        CHECK_OK(ctx, tt_prepare(ctx, t, &ro, &p, &st));
        int ok;
        size_t n = tile_selfint(ctx, p, &ok);
        CHECK(ok);
        CHECK_MSG(n == 0, "seed %u: %zu intersecting face pairs after preparation",
                  (unsigned)seed, n);
        CHECK_EQ(st.self_intersections_left, 0);
        jumps += st.radius_jumps;
        removed += st.branches_removed;
        tt_prepare_options o;
        tt_prepare_options_default(&o);
        o.verify_rounds = 0;
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p0, &st0));
        dirty_unverified += tile_selfint(ctx, p0, &ok) > 0;
        leaves_lost += st.short_leaves_removed - st0.short_leaves_removed;
        tt_tree_destroy(p0);
        tt_tree_destroy(p);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("%zu trees clean; without verification %zu of them self-intersect; radius jumps "
           "lowered %zu; verification removed %zu subtrees and %zu more short leaves\n",
           used, dirty_unverified, jumps, removed, leaves_lost);
    CHECK_EQ(used, 200);
    CHECK(dirty_unverified > 0);
    CHECK(jumps > 0);
    tt_context_destroy(ctx);
    return 0;
}

/* With its verification rounds spent, preparation finishes with rounds that
 * only remove the branches taking part in the pairs left, so even one round
 * of widening ends clean: the stress trees above (crossing branches, crowded
 * joints) with verify_rounds = 1.  Without the finish, seed 1 keeps 63
 * pairs.  Every removed branch is named in a warning. */
TEST(prepare_spent_rounds_finish_clean)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t removed = 0;
    for (uint64_t seed = 1; seed <= 6; seed++) {
        tt_tree *t, *p;
        CHECK_OK(ctx, stress_tree(ctx, seed, &t));
        tt_prepare_options o;
        tt_prepare_options_default(&o);
        removal_policy(&o);
        o.verify_rounds = 1;
        tt_prepare_stats st;
        CHECK_OK(ctx, tt_prepare(ctx, t, &o, &p, &st));
        int ok;
        size_t n = tile_selfint(ctx, p, &ok);
        CHECK(ok);
        CHECK_MSG(n == 0, "seed %u: %zu intersecting face pairs after %zu rounds", (unsigned)seed, n,
                  st.verify_rounds);
        CHECK(tt_tree_segment_count(p) > 1);
        size_t named = 0; /* a warning names each removed branch */
        for (size_t i = 0; i < tt_warning_count(ctx); i++)
            named += strncmp(tt_warning(ctx, i), "prepare: removed the branch leaving (", 37) == 0;
        CHECK_EQ(named, st.branches_removed);
        removed += st.branches_removed;
        tt_tree_destroy(p);
        tt_tree_destroy(t);
        tt_clear_warnings(ctx);
    }
    printf("subtrees removed: %zu\n", removed);
    tt_context_destroy(ctx);
    return 0;
}
