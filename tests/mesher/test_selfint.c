/* The triangle-triangle self-intersection test on hand-made meshes. */
#include "tt_test.h"
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint.h"

#include <math.h>
#include <string.h>

static int build(tt_context *ctx, tt_mesh *m, size_t np, const double *p, size_t nf, unsigned fs,
                 const uint32_t *f)
{
    tt_mesh_init(m);
    if (tt_mesh_reserve(ctx, m, np, nf, fs, 0, 0))
        return 1;
    memcpy(m->points, p, 3 * np * sizeof(double));
    memcpy(m->faces, f, fs * nf * sizeof(uint32_t));
    m->point_count = np;
    m->face_count = nf;
    return 0;
}

/* An open square tube (4 quads) along axis `ax` from -L to L, half-width w,
 * offset by `off`, appended to p/f. */
static void tube(double *p, size_t *np, uint32_t *f, size_t *nf, int ax, double L, double w,
                 const double off[3])
{
    uint32_t b = (uint32_t)*np;
    int i = (ax + 1) % 3, j = (ax + 2) % 3;
    double cs[4][2] = {{w, w}, {-w, w}, {-w, -w}, {w, -w}};
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 4; k++) {
            double *q = p + 3 * (*np)++;
            q[ax] = (e ? L : -L) + off[ax];
            q[i] = cs[k][0] + off[i];
            q[j] = cs[k][1] + off[j];
        }
    for (uint32_t k = 0; k < 4; k++) {
        uint32_t *q = f + 4 * (*nf)++;
        q[0] = b + k;
        q[1] = b + (k + 1) % 4;
        q[2] = b + 4 + (k + 1) % 4;
        q[3] = b + 4 + k;
    }
}

TEST(selfint_crossing_tubes)
{
    tt_context *ctx = tt_context_create(NULL);
    double p[48];
    uint32_t f[32];
    size_t np = 0, nf = 0, n;
    double o0[3] = {0, 0, 0}, o1[3] = {0, 0, 0.2};
    tube(p, &np, f, &nf, 0, 5, 1, o0);
    tube(p, &np, f, &nf, 1, 5, 1, o1);
    tt_mesh m;
    CHECK(!build(ctx, &m, np, p, nf, 4, f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    /* each of the 2 side walls (normal ±y) of tube 0 is crossed by both side
     * walls (normal ±x) of tube 1 and vice versa: 8 pairs */
    CHECK_EQ(n, 8);
    uint32_t pairs[32];
    CHECK_OK(ctx, tt_mesh_self_intersection_pairs_(ctx, &m, &n, pairs, 16));
    for (size_t i = 0; i < n; i++)
        CHECK(pairs[2 * i] < 4 && pairs[2 * i + 1] >= 4);
    tt_mesh_free(&m);
    /* the same tubes apart: nothing */
    np = nf = 0;
    double o2[3] = {0, 0, 3};
    tube(p, &np, f, &nf, 0, 5, 1, o0);
    tube(p, &np, f, &nf, 1, 5, 1, o2);
    CHECK(!build(ctx, &m, np, p, nf, 4, f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(selfint_touching_faces_not_counted)
{
    tt_context *ctx = tt_context_create(NULL);
    /* a closed cube: neighbours share edges, opposite corners share vertices */
    double p[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    uint32_t f[24] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
    tt_mesh m;
    size_t n = 99;
    CHECK(!build(ctx, &m, 8, p, 6, 4, f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    /* two coplanar quads sharing one vertex only, on opposite sides */
    double p2[21] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 0, 0, -1, -1, 0, 0, -1, 0};
    uint32_t f2[8] = {0, 1, 2, 3, 0, 4, 5, 6};
    CHECK(!build(ctx, &m, 7, p2, 2, 4, f2));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(selfint_folded_and_shared_vertex_crossing)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    size_t n;
    /* folded: quad 1 shares the edge 1-2 with quad 0 and lies back onto it */
    double p[18] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0, 0, 0.5, 1, 0};
    uint32_t f[8] = {0, 1, 2, 3, 1, 4, 5, 2};
    CHECK(!build(ctx, &m, 6, p, 2, 4, f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 1);
    tt_mesh_free(&m);
    /* the same fold opened to 90 degrees: touching along the edge only */
    double p3[18] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 1, 1, 1, 1};
    CHECK(!build(ctx, &m, 6, p3, 2, 4, f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    /* sharing vertex 0, the second quad pierces the first elsewhere */
    double p2[21] = {0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0, 1, 1, -1, 2, 2, -1, 1, 1, 1};
    uint32_t f2[8] = {0, 1, 2, 3, 0, 4, 5, 6};
    CHECK(!build(ctx, &m, 7, p2, 2, 4, f2));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 1);
    tt_mesh_free(&m);
    /* triangles: a shared-vertex pair that only touches, and a duplicate face */
    double p4[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 1};
    uint32_t f4[9] = {0, 1, 2, 0, 3, 4, 2, 1, 0};
    CHECK(!build(ctx, &m, 5, p4, 3, 3, f4));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 1); /* faces 0 and 2 are the same triangle */
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* A warped quad whose 0-2 split is a roof (ridge at height 1) and whose 1-3
 * split a valley (at height 0), and a small upright quad under the ridge
 * that only the valley cuts; the two diagonals have the same length, so the
 * shorter-diagonal split of the old test took the roof and counted 0. */
static const double roof_valley[24] = {-1, -1, 1,  1,  -1,   0,    1, 1,   1,   -1, 1,   0,
                                       0,  -0.1, -0.2, 0, 0.1, -0.2, 0, 0.1, 0.4, 0,  -0.1, 0.4};
static const uint32_t roof_valley_f[8] = {0, 1, 2, 3, 4, 5, 6, 7};

TEST(selfint_quad_counts_either_diagonal)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    size_t n = 0;
    CHECK(!build(ctx, &m, 8, roof_valley, 2, 4, roof_valley_f));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0); /* the shorter-diagonal split: the roof */
    CHECK_OK(ctx, tt_mesh_self_intersection_pairs_split_(ctx, &m, &n, NULL, 0, 0));
    CHECK_EQ(n, 1);
    /* the warp flattened (both splits in the plane z = 1, above it): clean */
    for (int k = 0; k < 4; k++)
        m.points[3 * k + 2] = 1;
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &n));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    /* a planar dart (reflex corner 2) whose 1-3 diagonal is the shorter and
     * lies outside it: split along it, its two triangles fold onto each
     * other; the face meets itself, the pair (0, 0) */
    double pd[12] = {-1, 0, 0, 2, -1, 0, 1.5, 0, 0, 2, 1, 0};
    uint32_t fd[4] = {0, 1, 2, 3}, pr[2] = {9, 9};
    CHECK(!build(ctx, &m, 4, pd, 1, 4, fd));
    CHECK_OK(ctx, tt_mesh_self_intersection_pairs_split_(ctx, &m, &n, pr, 1, 0));
    CHECK_EQ(n, 1);
    CHECK(pr[0] == 0 && pr[1] == 0);
    /* convex (corner 2 moved out): clean */
    m.points[6] = 2.5;
    CHECK_OK(ctx, tt_mesh_self_intersection_pairs_split_(ctx, &m, &n, NULL, 0, 0));
    CHECK_EQ(n, 0);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* tt_mesh_check counts folds apart: neighbours whose normals differ by more
 * than TT_FOLD_ANGLE_DEG. */
TEST(check_counts_folds)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_report r;
    /* quad 1 on the edge 1-2 of quad 0, opened to 60, 100 and 170 degrees
     * between the normals */
    static const double deg[3] = {60, 100, 170};
    static const size_t want[3] = {0, 1, 1};
    for (int c = 0; c < 3; c++) {
        double a = deg[c] * 3.14159265358979323846 / 180;
        double p[18] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1 + cos(a), 0, sin(a), 1 + cos(a), 1, sin(a)};
        uint32_t f[8] = {0, 1, 2, 3, 1, 4, 5, 2};
        CHECK(!build(ctx, &m, 6, p, 2, 4, f));
        CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
        CHECK_EQ(r.folds, want[c]);
        tt_mesh_free(&m);
    }
    tt_context_destroy(ctx);
    return 0;
}

/* tt_mesh_move_guarded: a square tipped through another square it faces is
 * held back (no new pair), while a move that makes no pair is made in full. */
TEST(move_guarded_makes_no_new_intersection)
{
    tt_context *ctx = tt_context_create(NULL);
    /* A at z = 0 over [0,2]^2; B at z = 1 over [0.5,1.5] x [0.5,1.5] */
    static const double p[] = {0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0,
                               0.5, 0.5, 1, 1.5, 0.5, 1, 1.5, 1.5, 1, 0.5, 1.5, 1};
    static const uint32_t f[] = {0, 1, 2, 3, 4, 5, 6, 7};
    tt_mesh m;
    CHECK(ctx && build(ctx, &m, 8, p, 2, 4, f) == 0);
    double to[24];
    memcpy(to, p, sizeof to);
    to[3 * 4 + 2] = to[3 * 7 + 2] = -1.0; /* B's left edge through A */
    size_t restored = 9, held = 0, count = 0;
    CHECK_OK(ctx, tt_mesh_move_guarded(ctx, &m, to, &restored, &held));
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &count));
    CHECK_EQ(count, 0);
    CHECK(held > 0);
    CHECK(m.points[3 * 4 + 2] > 0.0); /* held above A */
    /* the same target without the guard meets A: the test can see a miss */
    memcpy(m.points, to, sizeof to);
    CHECK_OK(ctx, tt_mesh_self_intersections_(ctx, &m, &count));
    CHECK(count > 0);
    /* a harmless move (B up by 1) is made in full */
    memcpy(m.points, p, sizeof to);
    memcpy(to, p, sizeof to);
    for (int k = 4; k < 8; ++k)
        to[3 * k + 2] = 2.0;
    CHECK_OK(ctx, tt_mesh_move_guarded(ctx, &m, to, &restored, &held));
    CHECK_EQ(held, 0);
    CHECK(fabs(m.points[3 * 5 + 2] - 2.0) < 1e-12);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
