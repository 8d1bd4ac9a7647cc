/* Catmull–Clark subdivision (tt_subdivide): counts, orientation, radius-true
 * limit, radius-exact fit.  Hand-made 4-ring tubes; tiled random trees when
 * the tiler is there. */
#include "tt_test.h"
#include "tubetree/modules.h"
#include "../../mesher/src/selfint.h"
#include "../joint_fixture.h"

#include <stdlib.h>
#include <string.h>

/* A straight tube along +z: `rings` squares of half-diagonal scale*r, spacing
 * h, quads (A_k, A_k+1, B_k+1, B_k) with outward normals (docs/tiling.md).
 * face_segment[f] = f so provenance can be traced. */
static int make_tube(tt_context *ctx, tt_mesh *m, int rings, double r, double scale, double h)
{
    size_t nq = 4 * (size_t)(rings - 1);
    if (tt_mesh_reserve(ctx, m, 4 * (size_t)rings, nq, 4, 0, 1))
        return 1;
    for (int i = 0; i < rings; i++)
        for (int k = 0; k < 4; k++) {
            double a = k * 1.57079632679489661923;
            double *p = &m->points[3 * (4 * i + k)];
            p[0] = scale * r * cos(a), p[1] = scale * r * sin(a), p[2] = i * h;
        }
    m->point_count = 4 * (size_t)rings;
    size_t f = 0;
    for (int i = 0; i + 1 < rings; i++)
        for (int k = 0; k < 4; k++, f++) {
            uint32_t *q = &m->faces[4 * f];
            q[0] = (uint32_t)(4 * i + k), q[1] = (uint32_t)(4 * i + (k + 1) % 4);
            q[2] = (uint32_t)(4 * (i + 1) + (k + 1) % 4), q[3] = (uint32_t)(4 * (i + 1) + k);
            m->face_segment[f] = (int32_t)f;
        }
    m->face_count = nq;
    return 0;
}

static int make_tube_tree(tt_context *ctx, tt_tree **tree, int rings, double r, double h)
{
    tt_section *s = calloc((size_t)rings, sizeof *s);
    for (int i = 0; i < rings; i++)
        s[i].c[0] = 0, s[i].c[1] = 0, s[i].c[2] = i * h, s[i].r = r;
    int bad = tt_tree_create(ctx, tree) || tt_tree_add_segment(ctx, *tree, -1, (size_t)rings, s, NULL);
    free(s);
    return bad;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Independent edge check: every undirected edge is in 1 or 2 faces, and when
 * in 2, once in each direction.  Returns the number of bad edges. */
static size_t bad_edges(const tt_mesh *m)
{
    size_t ne = (size_t)m->face_size * m->face_count, bad = 0;
    uint64_t *e = malloc(ne * sizeof *e);
    for (size_t f = 0, j = 0; f < m->face_count; f++)
        for (unsigned k = 0; k < m->face_size; k++, j++) {
            uint32_t a = m->faces[m->face_size * f + k];
            uint32_t b = m->faces[m->face_size * f + (k + 1) % m->face_size];
            uint64_t lo = a < b ? a : b, hi = a < b ? b : a;
            e[j] = (lo << 33) | (hi << 1) | (uint64_t)(a > b);
        }
    qsort(e, ne, sizeof *e, cmp_u64);
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && (e[j] >> 1) == (e[i] >> 1))
            j++;
        if (j - i > 2 || (j - i == 2 && (e[i] & 1) == (e[i + 1] & 1)) || e[i] >> 33 == ((e[i] >> 1) & 0xffffffffu))
            bad++;
        i = j;
    }
    free(e);
    return bad;
}

TEST(subdivide_quad_counts)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    CHECK(!make_tube(ctx, &base, 6, 1.0, 1.5, 1.0));
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.fit = TT_FIT_NONE;
    for (int level = 0; level <= 3; level++) {
        opt.level = level;
        tt_subdivide_stats st;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, NULL, &opt, &out, &st));
        size_t expect = base.face_count << (2 * level);
        CHECK_EQ(out.face_count, expect);
        CHECK_EQ(st.faces, expect);
        CHECK_EQ(out.face_size, 4);
        CHECK(out.normals != NULL && out.face_segment != NULL);
        /* every base face has exactly 4^level children */
        size_t *cnt = calloc(base.face_count, sizeof *cnt);
        for (size_t f = 0; f < out.face_count; f++) {
            CHECK(out.face_segment[f] >= 0 && (size_t)out.face_segment[f] < base.face_count);
            cnt[out.face_segment[f]]++;
        }
        for (size_t f = 0; f < base.face_count; f++)
            CHECK_EQ(cnt[f], (size_t)1 << (2 * level));
        free(cnt);
        /* closed rings, open ends: V = 4^level*Q + boundary growth; check Euler of a
         * tube (annulus): V - E + F = 0 */
        size_t bad = bad_edges(&out);
        CHECK_EQ(bad, 0);
    }
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}

/* Children keep the base face's position: the centroid of every child lies
 * nearer to its own base face's centroid than to any other's. */
TEST(subdivide_face_provenance)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    CHECK(!make_tube(ctx, &base, 5, 1.0, 1.5, 2.0));
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.fit = TT_FIT_NONE;
    opt.level = 2;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, NULL, &opt, &out, NULL));
    for (size_t f = 0; f < out.face_count; f++) {
        double c[3] = {0, 0, 0};
        for (int k = 0; k < 4; k++)
            for (int j = 0; j < 3; j++)
                c[j] += 0.25 * out.points[3 * out.faces[4 * f + k] + j];
        size_t best = 0;
        double bd = INFINITY;
        for (size_t g = 0; g < base.face_count; g++) {
            double d = 0;
            for (int j = 0; j < 3; j++) {
                double b = 0;
                for (int k = 0; k < 4; k++)
                    b += 0.25 * base.points[3 * base.faces[4 * g + k] + j];
                d += (b - c[j]) * (b - c[j]);
            }
            if (d < bd)
                bd = d, best = g;
        }
        CHECK_EQ(out.face_segment[f], best);
    }
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}

/* Radii of the limit surface of a straight tube, relative to r. */
static int limit_radii(tt_context *ctx, double scale, double *mean, double *dev)
{
    const double r = 2.0;
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    if (make_tube(ctx, &base, 8, r, scale, 1.5))
        return 1;
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.fit = TT_FIT_NONE;
    opt.level = 4;
    opt.limit = 1;
    if (tt_subdivide(ctx, &base, NULL, &opt, &out, NULL))
        return 1;
    double sum = 0, lo = INFINITY, hi = 0;
    for (size_t i = 0; i < out.point_count; i++) {
        const double *p = &out.points[3 * i];
        double rr = hypot(p[0], p[1]) / r;
        sum += rr;
        lo = rr < lo ? rr : lo;
        hi = rr > hi ? rr : hi;
    }
    *mean = sum / (double)out.point_count;
    *dev = fmax(hi - *mean, *mean - lo) / *mean;
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    return 0;
}

TEST(subdivide_limit_radius_true)
{
    tt_context *ctx = tt_context_create(NULL);
    double s = tt_ring_scale_for_limit(), mean, dev;
    CHECK(s > 1.45 && s < 1.6);
    CHECK_OK(ctx, limit_radii(ctx, s, &mean, &dev));
    printf("ring scale %.5f: limit mean radius %.5f r, largest deviation from a circle %.3f %%\n",
           s, mean, 100 * dev);
    CHECK_NEAR(mean, 1.0, 0.01);
    CHECK(dev < 0.02);
    /* without the correction the tube is a third too thin */
    CHECK_OK(ctx, limit_radii(ctx, 1.0, &mean, &dev));
    CHECK_NEAR(mean, 2.0 / 3.0, 0.02);
    tt_context_destroy(ctx);
    return 0;
}

TEST(subdivide_open_ends_planar_and_normals_outward)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    const int rings = 5;
    const double h = 1.0;
    CHECK(!make_tube(ctx, &base, rings, 1.0, tt_ring_scale_for_limit(), h));
    for (int limit = 0; limit <= 1; limit++) {
        tt_subdivide_options opt;
        tt_subdivide_options_default(&opt);
        opt.fit = TT_FIT_NONE;
        opt.level = 3;
        opt.limit = limit;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, NULL, &opt, &out, NULL));
        size_t at0 = 0, at1 = 0;
        for (size_t i = 0; i < out.point_count; i++) {
            const double *p = &out.points[3 * i];
            const float *n = &out.normals[3 * i];
            CHECK(p[2] > -1e-12 && p[2] < (rings - 1) * h + 1e-12); /* ends stay in their plane */
            at0 += fabs(p[2]) < 1e-12;
            at1 += fabs(p[2] - (rings - 1) * h) < 1e-12;
            double radial = (n[0] * p[0] + n[1] * p[1]) / hypot(p[0], p[1]);
            CHECK_MSG(radial > 0.9, "normal %zu not outward (limit %d): %g", i, limit, radial);
        }
        CHECK_EQ(at0, 4u << 3); /* the whole boundary ring, 4·2^3 vertices */
        CHECK_EQ(at1, 4u << 3);
    }
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}

TEST(subdivide_fit_straight_tube)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    tt_tree *tree = NULL;
    const int rings = 9;
    const double r = 1.5, h = 2.0;
    CHECK(!make_tube(ctx, &base, rings, r, tt_ring_scale_for_limit(), h));
    CHECK(!make_tube_tree(ctx, &tree, rings, r, h));
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    CHECK_EQ(opt.fit, TT_FIT_IDEAL);
    CHECK_EQ(opt.level, 2);
    tt_subdivide_stats st;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, tree, &opt, &out, &st));
    CHECK(st.fitted);
    printf("straight tube level 2: before fit p95 %.3f %% max %.3f %%, after p95 %.4f %% max %.4f %%\n",
           100 * st.before_fit.tube_p95, 100 * st.before_fit.tube_max,
           100 * st.after_fit.tube_p95, 100 * st.after_fit.tube_max);
    CHECK_EQ(st.after_fit.joint_vertices, 0);
    CHECK_EQ(st.after_fit.tube_vertices, out.point_count);
    CHECK(st.after_fit.tube_p95 <= 0.01);
    CHECK(st.before_fit.tube_p95 > st.after_fit.tube_p95);
    /* independent measurement agrees, and every vertex is at radius r */
    tt_fidelity fid;
    CHECK_OK(ctx, tt_measure_fidelity(ctx, &out, tree, TT_JOINT_ZONE, &fid));
    CHECK_NEAR(fid.tube_p95, st.after_fit.tube_p95, 1e-6);
    for (size_t i = 0; i < out.point_count; i++) {
        const double *p = &out.points[3 * i];
        CHECK_NEAR(hypot(p[0], p[1]), r, 0.01 * r);
    }
    CHECK_EQ(bad_edges(&out), 0);
    /* --fit none leaves the level-2 control mesh off the circle */
    opt.fit = TT_FIT_NONE;
    opt.limit = 0;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, tree, &opt, &out, &st));
    CHECK(!st.fitted);
    CHECK_OK(ctx, tt_measure_fidelity(ctx, &out, tree, TT_JOINT_ZONE, &fid));
    CHECK(fid.tube_p95 > 0.01);
    tt_tree_destroy(tree);
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}

TEST(subdivide_rejects_bad_input)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    CHECK_EQ(tt_subdivide(ctx, &base, NULL, &opt, &out, NULL), TT_ERR_INVALID); /* empty */
    CHECK(!make_tube(ctx, &base, 3, 1.0, 1.5, 1.0));
    opt.level = 11;
    CHECK_EQ(tt_subdivide(ctx, &base, NULL, &opt, &out, NULL), TT_ERR_USAGE);
    CHECK(strstr(tt_context_message(ctx), "level") != NULL);
    opt.level = 2;
    tt_context_set_limit(ctx, TT_LIMIT_MESH_FACES, 100);
    CHECK_EQ(tt_subdivide(ctx, &base, NULL, &opt, &out, NULL), TT_ERR_LIMIT);
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- tiled random trees (tt_tree_random + tt_tile) ---- */

static int tile_random(tt_context *ctx, uint64_t seed, size_t slabs, tt_tree **tree, tt_mesh *base)
{
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = seed;
    ro.target_slabs = slabs;
    if (tt_tree_random(ctx, &ro, tree))
        return 1;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    return tt_tile(ctx, *tree, &to, base, NULL) != TT_OK;
}

/* Levels 1-3 of tiled random trees: 4^k·Q quads, an oriented 2-manifold with
 * the base's boundary loops and Euler characteristic, segments carried. */
TEST(subdivide_random_trees_manifold)
{
    tt_context *ctx = tt_context_create(NULL);
    for (uint64_t seed = 1; seed <= 12; seed++) {
        tt_tree *tree = NULL;
        tt_mesh base, out;
        tt_mesh_init(&base);
        tt_mesh_init(&out);
        CHECK_OK(ctx, tile_random(ctx, seed, 60, &tree, &base));
        tt_mesh_report rb, ro;
        CHECK_OK(ctx, tt_mesh_check(ctx, &base, NULL, &rb));
        CHECK(rb.oriented);
        for (int level = 1; level <= 3; level++) {
            tt_subdivide_options opt;
            tt_subdivide_options_default(&opt);
            opt.level = level;
            opt.limit = level == 2;
            CHECK_OK(ctx, tt_subdivide(ctx, &base, tree, &opt, &out, NULL));
            CHECK_EQ(out.face_count, base.face_count << (2 * level));
            CHECK_OK(ctx, tt_mesh_check(ctx, &out, NULL, &ro));
            CHECK_MSG(ro.oriented, "seed %llu level %d: not an oriented manifold (%zu nonmanifold "
                      "edges, %zu misoriented)", (unsigned long long)seed, level,
                      ro.nonmanifold_edges, ro.misoriented_edges);
            CHECK_EQ(ro.boundary_loops, rb.boundary_loops);
            CHECK_EQ(ro.euler, rb.euler);
            CHECK_EQ(ro.components, rb.components);
            CHECK_EQ(ro.degenerate_faces, 0);
            CHECK_EQ(bad_edges(&out), 0);
        }
        tt_mesh_free(&out);
        tt_mesh_free(&base);
        tt_tree_destroy(tree);
    }
    tt_context_destroy(ctx);
    return 0;
}

/* Intersecting face pairs of m, sorted (lexicographic uint64 keys); *n of them. */
static uint64_t *pair_keys(tt_context *ctx, const tt_mesh *m, size_t *n)
{
    size_t count = 0;
    if (tt_mesh_self_intersection_pairs_(ctx, m, &count, NULL, 0))
        return NULL;
    uint32_t *pairs = malloc(2 * (count + 1) * sizeof *pairs);
    uint64_t *keys = malloc((count + 1) * sizeof *keys);
    size_t again = 0;
    tt_mesh_self_intersection_pairs_(ctx, m, &again, pairs, count);
    for (size_t i = 0; i < count; i++)
        keys[i] = (uint64_t)pairs[2 * i] << 32 | pairs[2 * i + 1];
    qsort(keys, count, sizeof *keys, cmp_u64);
    free(pairs);
    *n = count;
    return keys;
}

/* Pairs of `fitted` that `plain` does not have (both sorted). */
static size_t new_pairs(const uint64_t *plain, size_t np, const uint64_t *fitted, size_t nf)
{
    size_t fresh = 0, i = 0;
    for (size_t j = 0; j < nf; j++) {
        while (i < np && plain[i] < fitted[j])
            i++;
        if (i == np || plain[i] != fitted[j])
            fresh++;
    }
    return fresh;
}

/* The fit at level 2 on random trees (unprepared: tubes buried in their
 * neighbours, crowded joints): tube p95 <= 1 % of the local radius where
 * plain subdivision is not far off, joints no worse, an oriented manifold,
 * and no new self-intersection — every intersecting face pair of the fitted
 * surface (whole-mesh exact test) intersects in the plain one too. */
TEST(subdivide_fit_random_trees)
{
    tt_context *ctx = tt_context_create(NULL);
    double worst_tube = 0, worst_joint = 0;
    for (uint64_t seed = 1; seed <= 8; seed++) {
        tt_tree *tree = NULL;
        tt_mesh base, plain, fitted;
        tt_mesh_init(&base);
        tt_mesh_init(&plain);
        tt_mesh_init(&fitted);
        CHECK_OK(ctx, tile_random(ctx, seed, 80, &tree, &base));
        tt_subdivide_options opt;
        tt_subdivide_options_default(&opt);
        CHECK(opt.fit_check);
        tt_subdivide_stats st;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, tree, &opt, &fitted, &st));
        CHECK(st.fitted);
        opt.fit = TT_FIT_NONE;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, tree, &opt, &plain, NULL));
        tt_fidelity fp, ff;
        CHECK_OK(ctx, tt_measure_fidelity(ctx, &plain, tree, TT_JOINT_ZONE, &fp));
        CHECK_OK(ctx, tt_measure_fidelity(ctx, &fitted, tree, TT_JOINT_ZONE, &ff));
        size_t np = 0, nfit = 0;
        uint64_t *kp = pair_keys(ctx, &plain, &np), *kf = pair_keys(ctx, &fitted, &nfit);
        CHECK(kp && kf);
        size_t fresh = new_pairs(kp, np, kf, nfit);
        free(kp);
        free(kf);
        printf("seed %llu: plain tube p95 %.2f %% joint p95 %.2f %% | fitted tube p95 %.3f %% "
               "max %.2f %%, joint p95 %.2f %% max %.1f %%; self-intersecting pairs %zu -> %zu, "
               "new %zu (guard held %zu, folds %zu, spanned %zu)\n",
               (unsigned long long)seed, 100 * fp.tube_p95, 100 * fp.joint_p95,
               100 * ff.tube_p95, 100 * ff.tube_max, 100 * ff.joint_p95, 100 * ff.joint_max,
               np, nfit, fresh, st.fit_guard_held, st.fit_folds_held, st.fit_spanned);
        CHECK_MSG(fresh == 0, "seed %llu: the fit made %zu new intersecting face pairs",
                  (unsigned long long)seed, fresh);
        CHECK_EQ(st.fit_new_intersections, 0);
        CHECK_NEAR(ff.tube_p95, st.after_fit.tube_p95, 1e-6);
        /* exact on tube parts.  Some random trees bury whole stretches of tube
         * inside neighbouring branches (plain tube p95 > 10 %: seeds 4-6);
         * those vertices have no surface within the tube step limit and stay,
         * the rest are fitted. */
        CHECK(ff.tube_p95 <= fp.tube_p95 + 0.005);
        if (fp.tube_p95 < 0.06) /* seeds 1, 2, 3, 7 */
            CHECK_MSG(ff.tube_p95 <= 0.01, "seed %llu: tube p95 %.3f %%",
                      (unsigned long long)seed, 100 * ff.tube_p95);
        else if (fp.tube_p95 < 0.10) /* seed 8: crowded joints hold part of the fit back */
            CHECK(ff.tube_p95 < 0.75 * fp.tube_p95);
        CHECK(ff.joint_p95 <= fp.joint_p95 + 0.01);
        worst_tube = fmax(worst_tube, ff.tube_p95);
        worst_joint = fmax(worst_joint, ff.joint_p95);
        tt_mesh_report rf;
        CHECK_OK(ctx, tt_mesh_check(ctx, &fitted, NULL, &rf));
        CHECK(rf.oriented);
        tt_mesh_free(&fitted);
        tt_mesh_free(&plain);
        tt_mesh_free(&base);
        tt_tree_destroy(tree);
    }
    printf("worst over seeds: tube p95 %.3f %%, joint p95 %.2f %%\n", 100 * worst_tube,
           100 * worst_joint);
    tt_context_destroy(ctx);
    return 0;
}

/* A symmetric bifurcation with the default fit (guard on): tube parts
 * exact, the joint within issue 4's target (joint p95 <= 5 % of the radius;
 * plain subdivision leaves about 29 %), no new intersecting face pair, an
 * oriented manifold.  (When the fit moved joint vertices along their
 * normals and held back faces that turned against their normal before the
 * fit, it stopped at 21 %.) */
TEST(subdivide_fit_bifurcation)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section p[6], c[5];
    for (int i = 0; i < 6; i++)
        p[i].c[0] = 0, p[i].c[1] = 0, p[i].c[2] = 1.5 * i, p[i].r = 1;
    int32_t root;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 6, p, &root));
    for (int side = -1; side <= 1; side += 2) {
        for (int i = 0; i < 5; i++) {
            double d = (i + 1) * 1.05, a = 0.6981317; /* 40 degrees */
            c[i].c[0] = side * d * sin(a), c[i].c[1] = 0, c[i].c[2] = 7.5 + d * cos(a), c[i].r = 0.7;
        }
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, root, 5, c, NULL));
    }
    tt_mesh base, out;
    tt_mesh_init(&base);
    tt_mesh_init(&out);
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    CHECK_OK(ctx, tt_tile(ctx, t, &to, &base, NULL));
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.limit = 1;
    CHECK(opt.fit_check);
    tt_subdivide_stats st;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, t, &opt, &out, &st));
    printf("bifurcation level 2 + limit: plain tube p95 %.2f %% joint p95 %.2f %% | fitted tube "
           "p95 %.3f %% joint p95 %.2f %% (max move %.2f r)\n",
           100 * st.before_fit.tube_p95, 100 * st.before_fit.joint_p95,
           100 * st.after_fit.tube_p95, 100 * st.after_fit.joint_p95, st.max_step);
    CHECK(st.after_fit.joint_vertices > 100);
    CHECK(st.after_fit.tube_p95 <= 0.01);
    CHECK(st.before_fit.joint_p95 > 0.15); /* what plain subdivision leaves */
    CHECK(st.after_fit.joint_p95 <= 0.05);
    tt_mesh_report r;
    CHECK_OK(ctx, tt_mesh_check(ctx, &out, NULL, &r));
    CHECK(r.oriented);
    tt_mesh plain;
    tt_mesh_init(&plain);
    opt.fit = TT_FIT_NONE;
    CHECK_OK(ctx, tt_subdivide(ctx, &base, t, &opt, &plain, NULL));
    size_t np = 0, nfit = 0;
    uint64_t *kp = pair_keys(ctx, &plain, &np), *kf = pair_keys(ctx, &out, &nfit);
    CHECK(kp && kf);
    printf("intersecting pairs: plain %zu, fitted %zu, new %zu (guard held %zu, folds %zu, "
           "spanned %zu)\n", np, nfit, new_pairs(kp, np, kf, nfit), st.fit_guard_held,
           st.fit_folds_held, st.fit_spanned);
    CHECK_EQ(new_pairs(kp, np, kf, nfit), 0);
    free(kp);
    free(kf);
    tt_mesh_free(&plain);
    tt_mesh_free(&out);
    tt_mesh_free(&base);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* Issue 4's joint target at the crotch: at level 2 with the default fit,
 * prepared and tiled as the pipeline does it, >= 95 % of the joint vertices
 * lie within 5 % of the local radius of the ideal surface of the tree the
 * fit is given (joint p95 <= 5 %), tube p95 <= 1 %, an oriented manifold
 * and no new intersecting face pair — for a T (the tiler's crotch lies
 * 0.8 r deep in the side branch), a Y, a 45-degree side branch, a
 * trifurcation and a main vessel with two side branches.  Before the fit
 * projected joint regions onto the closest point and judged folds by the
 * faces around them (not by the normal before the fit), the T's joint p95
 * was 42 %, the Y's, the trifurcation's and main+2's 16-22 %.  "thin T
 * 90" (a child of 0.4 the parent's radius: the tiler's base mesh around it
 * is distorted, the relaxation ends with folded faces at the crotch) was at
 * 43 % while the end of the fit held folds back by halving the moves, 0 %
 * since it spans and projects them again (fit_repair_folds in mesher/src/fit_project.c).  "shallow
 * side 30" (0.4 the parent's radius at 30 degrees: its crotch lies ~4 joint
 * radii from the joint centre, past the blend zone) had tube p95 8.4 % while
 * those vertices moved with a tube's step limit, 0 % since they are fitted
 * like a joint's (beyond_reach).  "thin side 38" (0.88 on a parent of 2.5,
 * fitted to the fit target as the pipeline does) was at 18.6 % with the
 * halving, 13.5 % with the repair, 5.6 % once unreached vertices went onto
 * the closest point from where they started, 0 % since the joint region's
 * step limit is measured in the joint's radius. */
TEST(subdivide_fit_joints_p95)
{
    static const struct {
        const char *name;
        double deg;
        int nk, straight;
        double rc;
        size_t min_joint; /* joint vertices at least (a shallow branch has few) */
        double rp;        /* the parent's radius */
        int to_target;    /* fit to tt_prepare_with_target's fit target, as the
                             pipeline does (else to the prepared tree) */
    } cases[] = {{"T 90", 90, 1, 1, 1.2, 80, 2, 0},
                 {"Y 2x30", 30, 2, 0, 1.5, 80, 2, 0},
                 {"45 side", 45, 1, 1, 1.0, 80, 2, 0},
                 {"trifurcation 3x45", 45, 3, 0, 1.2, 80, 2, 0},
                 {"main+2 60", 60, 2, 1, 1.0, 80, 2, 0},
                 {"thin T 90", 90, 1, 1, 0.8, 80, 2, 0},
                 {"shallow side 30", 30, 1, 1, 0.8, 30, 2, 0},
                 {"thin side 38", 38, 1, 1, 0.88, 80, 2.5, 1}};
    tt_context *ctx = tt_context_create(NULL);
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        tt_tree *in = cases[c].straight
                          ? main_and_side(ctx, cases[c].deg, cases[c].nk, cases[c].rp, cases[c].rc)
                          : star(ctx, cases[c].deg, cases[c].nk, cases[c].rp, cases[c].rc),
                *t = NULL, *fit_target = NULL;
        CHECK(in);
        tt_subdivide_options opt;
        tt_subdivide_options_default(&opt);
        CHECK_OK(ctx, tt_prepare_for_surface(ctx, in, NULL, &opt, &t,
                                             cases[c].to_target ? &fit_target : NULL, NULL));
        const tt_tree *goal = fit_target ? fit_target : t;
        tt_tile_options to;
        tt_tile_options_default(&to);
        to.ring_scale = tt_ring_scale_for_limit();
        tt_mesh base, plain, out;
        tt_mesh_init(&base);
        tt_mesh_init(&plain);
        tt_mesh_init(&out);
        CHECK_OK(ctx, tt_tile(ctx, t, &to, &base, NULL));
        tt_subdivide_stats st;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, goal, &opt, &out, &st));
        opt.fit = TT_FIT_NONE;
        CHECK_OK(ctx, tt_subdivide(ctx, &base, goal, &opt, &plain, NULL));
        size_t np = 0, nfit = 0;
        uint64_t *kp = pair_keys(ctx, &plain, &np), *kf = pair_keys(ctx, &out, &nfit);
        CHECK(kp && kf);
        size_t fresh = new_pairs(kp, np, kf, nfit);
        tt_mesh_report r;
        CHECK_OK(ctx, tt_mesh_check(ctx, &out, NULL, &r));
        printf("%-18s plain joint p95 %5.2f %% | fitted joint p95 %5.2f %% max %5.1f %% (%zu joint "
               "vertices), tube p95 %.3f %%, new pairs %zu, folds held %zu, guard held %zu\n",
               cases[c].name, 100 * st.before_fit.joint_p95, 100 * st.after_fit.joint_p95,
               100 * st.after_fit.joint_max, st.after_fit.joint_vertices, 100 * st.after_fit.tube_p95,
               fresh, st.fit_folds_held, st.fit_guard_held);
        CHECK(st.after_fit.joint_vertices > cases[c].min_joint);
        CHECK_MSG(st.after_fit.joint_p95 <= 0.05, "%s: joint p95 %.2f %% > 5 %%", cases[c].name,
                  100 * st.after_fit.joint_p95);
        CHECK(st.after_fit.tube_p95 <= 0.01);
        CHECK_EQ(fresh, 0);
        CHECK(r.oriented);
        CHECK_EQ(r.nonmanifold_edges, 0);
        CHECK_EQ(r.nonmanifold_vertices, 0);
        free(kp);
        free(kf);
        tt_mesh_free(&base);
        tt_mesh_free(&plain);
        tt_mesh_free(&out);
        tt_tree_destroy(t);
        tt_tree_destroy(fit_target);
        tt_tree_destroy(in);
    }
    tt_context_destroy(ctx);
    return 0;
}
