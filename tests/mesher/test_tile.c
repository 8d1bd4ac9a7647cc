/* The tiler (paper §2.3): counting rules of §2.4.1 and Table 1, 2-manifold
 * base meshes for hand-made and random trees, outward normals, twist. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* n sections from c + step*d (not including c), radius r */
static void line(tt_section *out, size_t n, const double c[3], const double d[3], double step,
                 double r)
{
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (size_t i = 0; i < n; i++) {
        for (int j = 0; j < 3; j++)
            out[i].c[j] = c[j] + (double)(i + 1) * step * d[j] / l;
        out[i].r = r;
    }
}

/* end centre of segment s */
static const double *end_of(const tt_tree *t, int32_t s)
{
    const tt_segment *g = &tt_tree_segments(t)[s];
    return tt_tree_sections(t)[g->first + g->count - 1].c;
}

/* a root along d from c: n sections (n-1 slabs) */
static int32_t root(tt_context *ctx, tt_tree *t, const double c[3], const double d[3], size_t n,
                    double r)
{
    tt_section s[64];
    s[0].c[0] = c[0], s[0].c[1] = c[1], s[0].c[2] = c[2], s[0].r = r;
    line(s + 1, n - 1, c, d, 1.0, r);
    int32_t idx = -1;
    if (tt_tree_add_segment(ctx, t, -1, n, s, &idx))
        return -1;
    return idx;
}

/* a child of p along d: n slabs */
static int32_t child(tt_context *ctx, tt_tree *t, int32_t p, const double d[3], size_t n, double r)
{
    tt_section s[64];
    line(s, n, end_of(t, p), d, 1.0, r);
    int32_t idx = -1;
    if (tt_tree_add_segment(ctx, t, p, n, s, &idx))
        return -1;
    return idx;
}

/* direction at polar angle th (deg) from +z, azimuth ph (deg) */
static void polar(double th, double ph, double d[3])
{
    th *= PI / 180, ph *= PI / 180;
    d[0] = sin(th) * cos(ph), d[1] = sin(th) * sin(ph), d[2] = cos(th);
}

static double signed_volume(const tt_mesh *m)
{
    double v = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t *q = &m->faces[4 * f];
        const double *a = &m->points[3 * q[0]];
        for (int k = 1; k < 3; k++) {
            const double *b = &m->points[3 * q[k]], *c = &m->points[3 * q[k + 1]];
            v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                 a[2] * (b[0] * c[1] - b[1] * c[0]);
        }
    }
    return v / 6;
}

static size_t faces_of(const tt_mesh *m, int32_t seg)
{
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++)
        n += m->face_segment[f] == seg;
    return n;
}

/* Tile open and capped; assert the counting rules and the 2-manifold checks
 * for every tree.  Leaves the open mesh in *m and its stats in *st. */
static int verify(tt_context *ctx, const tt_tree *t, tt_straightest crit, tt_mesh *m,
                  tt_tile_stats *st)
{
    for (int caps = 1; caps >= 0; caps--) {
        tt_tile_options o;
        tt_tile_options_default(&o);
        o.caps = caps;
        o.straightest = crit;
        CHECK_OK(ctx, tt_tile(ctx, t, &o, m, st));
        size_t S = tt_tree_slab_count(t), R = tt_tree_component_count(t);
        size_t L = st->leaves, B = st->branches, Z = st->all_backward_joints;
        CHECK_EQ(st->slabs, S);
        CHECK_EQ(st->components, R);
        CHECK_EQ(st->segments, tt_tree_segment_count(t));
        CHECK_EQ(st->vertices, 4 * S + 4 * R);
        CHECK_EQ(m->point_count, 4 * S + 4 * R);
        CHECK_EQ(st->quads, 4 * S - B + Z + (caps ? L + R : 0));
        CHECK_EQ(m->face_count, st->quads);
        /* B = children that are not the straightest of their joint */
        CHECK_EQ(B, (st->segments - R) - (st->joints - Z));
        CHECK_EQ(st->chains + st->branching_joints, st->joints);
        CHECK_EQ(st->leaves + st->joints, st->segments);
        CHECK(st->backward <= B);
        /* visits = 4 J_f + 4 J_b + 3 B with J_b <= joints */
        size_t rest = st->tilejoint_visits - 4 * (st->joints - Z) - 3 * B;
        CHECK(rest % 4 == 0 && rest / 4 <= st->joints);
        CHECK(rest / 4 >= Z);
        size_t pts, fcs;
        CHECK_OK(ctx, tt_tile_bound(ctx, t, &o, &pts, &fcs));
        CHECK_EQ(pts, m->point_count);
        CHECK_EQ(fcs, m->face_count);
        tt_mesh_report rep;
        CHECK_OK(ctx, tt_mesh_check(ctx, m, NULL, &rep));
        CHECK_EQ(rep.nonmanifold_edges, 0);
        CHECK_EQ(rep.misoriented_edges, 0);
        CHECK_EQ(rep.nonmanifold_vertices, 0);
        CHECK_EQ(rep.degenerate_faces, 0);
        CHECK_EQ(rep.unused_vertices, 0);
        CHECK_EQ(rep.components, R);
        CHECK(rep.manifold && rep.oriented);
        if (caps) {
            CHECK(rep.closed);
            CHECK_EQ(rep.euler, 2 * (long)R);
            CHECK_EQ(rep.boundary_edges, 0);
        } else {
            CHECK_EQ(rep.euler, (long)R - (long)L);
            CHECK_EQ(rep.boundary_loops, L + R);
            CHECK_EQ(rep.boundary_edges, 4 * (L + R));
        }
        for (size_t f = 0; f < m->face_count; f++)
            CHECK(m->face_segment[f] >= 0 && (size_t)m->face_segment[f] < st->segments);
    }
    return 0;
}

static const double O[3] = {0, 0, 0}, Z_[3] = {0, 0, 1};

/* Table 1, DS1: n = 3, sum m = 15, S = 12, one bifurcation, both forward. */
static tt_tree *table1_ds1(tt_context *ctx, const double at[3])
{
    tt_tree *t;
    if (tt_tree_create(ctx, &t))
        return NULL;
    int32_t r = root(ctx, t, at, Z_, 5, 1.0);
    double a[3], b[3];
    polar(30, 0, a);
    polar(30, 180, b);
    child(ctx, t, r, a, 4, 0.7);
    child(ctx, t, r, b, 4, 0.7);
    return t;
}

TEST(tile_table1_row1)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = table1_ds1(ctx, O);
    CHECK(t && tt_tree_segment_count(t) == 3);
    CHECK_EQ(tt_tree_section_count(t), 15);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.vertices, 52);
    CHECK_EQ(st.quads, 47);
    CHECK_EQ(st.tilejoint_visits, 7);
    CHECK_EQ(st.cross_sections, 15);
    CHECK_EQ(st.branches, 1);
    CHECK_EQ(st.straightest, 1);
    CHECK_EQ(st.chains, 0);
    CHECK_EQ(st.backward, 0);
    /* outward: the capped surface encloses a positive volume */
    tt_tile_options o;
    tt_tile_options_default(&o);
    o.caps = 1;
    CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
    CHECK_EQ(st.quads, 47 + 3);
    CHECK(signed_volume(&m) > 0);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_bifurcation_trifurcation)
{
    tt_context *ctx = tt_context_create(NULL);
    for (int n = 2; n <= 3; n++) {
        tt_tree *t;
        CHECK_OK(ctx, tt_tree_create(ctx, &t));
        int32_t r = root(ctx, t, O, Z_, 4, 1.0);
        double d[3];
        polar(0, 0, d);
        child(ctx, t, r, d, 3, 0.9);
        for (int j = 1; j < n; j++) {
            polar(45, 20 + 120.0 * j, d);
            child(ctx, t, r, d, 3, 0.5);
        }
        tt_mesh m;
        tt_mesh_init(&m);
        tt_tile_stats st;
        if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
            return 1;
        CHECK_EQ(st.branches, (size_t)(n - 1));
        CHECK_EQ(st.tilejoint_visits, 4 + 3 * (size_t)(n - 1));
        CHECK_EQ(st.quads, 4 * st.slabs - (size_t)(n - 1));
        CHECK_EQ(faces_of(&m, 1), 4 * 3 - (size_t)(n - 1)); /* straight child hosts them */
        tt_tile_options o;
        tt_tile_options_default(&o);
        o.caps = 1;
        CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
        CHECK(signed_volume(&m) > 0);
        tt_mesh_free(&m);
        tt_tree_destroy(t);
    }
    tt_context_destroy(ctx);
    return 0;
}

/* Fig. 3: six children; n1, n3 negative; n5 positive but backward against
 * n_avg; n0, n2, n4 forward; n0 the straightest. */
TEST(tile_sixfurcation_fig3)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0);
    double th88 = 88 * PI / 180;
    double dirs[6][3] = {{0, 0, 1},   {0, 0.8, -0.6},   {0.866, 0, 0.5},
                         {-0.6, -0.3, -0.74}, {0.6, -0.6, 0.53}, {-sin(th88), 0, cos(th88)}};
    for (int j = 0; j < 6; j++)
        child(ctx, t, r, dirs[j], 3, j == 0 ? 0.9 : 0.35);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.backward, 3);
    CHECK_EQ(st.branches, 5);
    CHECK_EQ(st.all_backward_joints, 0);
    CHECK_EQ(st.tilejoint_visits, 4 + 4 + 3 * 5); /* J_f + J_b + 3B */
    CHECK_EQ(faces_of(&m, 1), 4 * 3 - 2);         /* n0 hosts n2 and n4 */
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_three_children_one_quadrant)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0);
    child(ctx, t, r, Z_, 3, 0.9);
    int32_t c[3];
    for (int j = 0; j < 3; j++) {
        double d[3];
        polar(30 + 15 * j, 135, d); /* same azimuth: one quadrant */
        c[j] = child(ctx, t, r, d, 3, 0.3);
    }
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    /* by direction, n_avg leans so far towards the three that c[0] would be
     * the straightest: take the widest (the straight child) instead */
    if (verify(ctx, t, TT_STRAIGHTEST_DIAMETER, &m, &st))
        return 1;
    CHECK_EQ(st.branches, 3);
    CHECK_EQ(st.tilejoint_visits, 4 + 9);
    /* Fig. 7c chain: straight child hosts c0, c0 hosts c1, c1 hosts c2 */
    CHECK_EQ(faces_of(&m, 1), 12 - 1);
    CHECK_EQ(faces_of(&m, c[0]), 12 - 1);
    CHECK_EQ(faces_of(&m, c[1]), 12 - 1);
    CHECK_EQ(faces_of(&m, c[2]), 12);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_many_nearly_parallel_children)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0);
    child(ctx, t, r, Z_, 3, 0.9);
    const int n = 300; /* deep TileJoint work stack */
    for (int j = 0; j < n; j++) {
        double d[3];
        polar(40 + 0.001 * j, 60 + 0.01 * j, d);
        child(ctx, t, r, d, 2, 0.2);
    }
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.branches, (size_t)n);
    CHECK_EQ(st.tilejoint_visits, 4 + 3 * (size_t)n);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_all_backward_joint_and_chain)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0);
    double a[3], b[3];
    polar(120, 0, a);
    polar(150, 200, b);
    child(ctx, t, r, a, 3, 0.5);
    child(ctx, t, r, b, 3, 0.5);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.all_backward_joints, 1);
    CHECK_EQ(st.backward, 2);
    CHECK_EQ(st.branches, 2);
    CHECK_EQ(st.tilejoint_visits, 4 + 6);
    CHECK_EQ(st.quads, 4 * st.slabs - 2 + 1);
    tt_tree_destroy(t);

    /* a chain: one straight child, then one that turns back (all-backward) */
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    r = root(ctx, t, O, Z_, 3, 1.0);
    int32_t c = child(ctx, t, r, Z_, 3, 1.0);
    double back[3];
    polar(175, 10, back);
    child(ctx, t, c, back, 2, 0.5);
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.chains, 2);
    CHECK_EQ(st.branching_joints, 0);
    CHECK_EQ(st.all_backward_joints, 1);
    CHECK_EQ(st.branches, 1);
    CHECK_EQ(st.tilejoint_visits, 4 + 4 + 3);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* One-slab segments whose end joints have backward children: their only slab
 * was already emitted and partly taken over by a sibling's transition patch. */
TEST(tile_one_slab_segments_with_backward_grandchildren)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 3, 1.0);
    int32_t a = child(ctx, t, r, Z_, 1, 1.0); /* straightest, one slab */
    double d[3];
    polar(45, 135, d);
    int32_t b = child(ctx, t, r, d, 1, 0.5); /* attached to a's only slab */
    for (int j = 0; j < 4; j++) {             /* some in b's quadrant */
        polar(110 + 15 * j, 135 + (j % 2) * 90, d);
        child(ctx, t, a, d, 2, 0.3);
    }
    polar(10, 0, d);
    child(ctx, t, a, d, 2, 0.8);
    for (int j = 0; j < 3; j++) { /* backward against b (b leaves at polar 45, azimuth 135) */
        polar(135 + 15 * (j - 1), 315 + 40 * (j - 1), d);
        int32_t g = child(ctx, t, b, d, 1, 0.2);
        polar(135 - 15 * (j - 1), 135, d); /* and back again against g */
        child(ctx, t, g, d, 1, 0.1);
    }
    /* a one-slab root with a backward child */
    double at[3] = {40, 0, 0};
    int32_t r2 = root(ctx, t, at, Z_, 2, 1.0);
    polar(130, 45, d);
    child(ctx, t, r2, d, 2, 0.4);
    child(ctx, t, r2, Z_, 2, 0.8);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    for (int crit = 0; crit < 3; crit++)
        if (verify(ctx, t, (tt_straightest)crit, &m, &st))
            return 1;
    CHECK(st.backward >= 9);
    CHECK(st.all_backward_joints >= 2);
    CHECK_EQ(st.components, 2);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_several_roots)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    for (int i = 0; i < 3; i++) {
        double at[3] = {20.0 * i, 0, 0};
        int32_t r = root(ctx, t, at, Z_, 5, 1.0);
        double a[3], b[3];
        polar(30, 0, a);
        polar(30, 180, b);
        child(ctx, t, r, a, 4, 0.7);
        child(ctx, t, r, b, 4, 0.7);
    }
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    if (verify(ctx, t, TT_STRAIGHTEST_DIRECTION, &m, &st))
        return 1;
    CHECK_EQ(st.vertices, 3 * 52);
    CHECK_EQ(st.quads, 3 * 47);
    CHECK_EQ(st.tilejoint_visits, 3 * 7);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_straightest_criteria)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 3, 1.0);
    double a[3], b[3];
    polar(10, 0, a);
    polar(40, 180, b);
    int32_t ca = child(ctx, t, r, a, 2, 0.4);  /* straightest by direction */
    int32_t cb = child(ctx, t, r, b, 2, 0.9);  /* widest */
    int32_t g = child(ctx, t, ca, a, 5, 0.3);  /* ca has the larger subtree */
    (void)g;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    tt_tile_options o;
    tt_tile_options_default(&o);
    /* the straightest child hosts the other: one of its slots is taken */
    CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
    CHECK_EQ(faces_of(&m, ca), 7);
    CHECK_EQ(faces_of(&m, cb), 8);
    o.straightest = TT_STRAIGHTEST_DIAMETER;
    CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
    CHECK_EQ(faces_of(&m, ca), 8);
    CHECK_EQ(faces_of(&m, cb), 7);
    o.straightest = TT_STRAIGHTEST_SUBTREE;
    CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
    CHECK_EQ(faces_of(&m, ca), 7);
    o.straightest = (tt_straightest)7;
    CHECK_EQ(tt_tile(ctx, t, &o, &m, &st), TT_ERR_USAGE);
    CHECK_EQ(m.face_count, 0);
    tt_tree_destroy(t);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_ring_geometry)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = table1_ds1(ctx, O);
    tt_tile_options o;
    tt_tile_options_default(&o);
    o.ring_scale = 1.5;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    CHECK_OK(ctx, tt_tile(ctx, t, &o, &m, &st));
    /* root ring 0: centre (0,0,0), radius 1: corners at 1.5, V0 V1 V2 V3 CCW about +z */
    for (int k = 0; k < 4; k++) {
        const double *p = &m.points[3 * k];
        CHECK_NEAR(sqrt(p[0] * p[0] + p[1] * p[1]), 1.5, 1e-12);
        CHECK_NEAR(p[2], 0, 1e-12);
    }
    const double *p0 = &m.points[0], *p1 = &m.points[3];
    CHECK(p0[0] * p1[1] - p0[1] * p1[0] > 0);
    o.ring_scale = 0;
    CHECK_EQ(tt_tile(ctx, t, &o, &m, &st), TT_ERR_USAGE);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_twist_small_on_tubes)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    /* straight */
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    double d[3] = {1, 2, 3};
    root(ctx, t, O, d, 30, 1.0);
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    CHECK(st.max_twist_deg < 1e-6);
    tt_tree_destroy(t);
    /* a helix, 20 sections per turn, with a branch */
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    tt_section s[60];
    for (int i = 0; i < 60; i++) {
        double a = 2 * PI * i / 20.0;
        s[i].c[0] = 5 * cos(a), s[i].c[1] = 5 * sin(a), s[i].c[2] = 0.6 * i;
        s[i].r = 0.8;
    }
    int32_t r;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 60, s, &r));
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    CHECK(st.max_twist_deg < 1.0);
    CHECK(st.max_twist_deg > 1e-9); /* measured: a helix is not twist-free in this measure */
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(tile_degenerate_input_no_nan)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    /* repeated centres and a 180-degree turn */
    tt_section s[6] = {{{0, 0, 0}, 1}, {{0, 0, 0}, 1}, {{0, 0, 2}, 1},
                       {{0, 0, 2}, 1}, {{0, 0, 0.5}, 1}, {{0, 0, -1}, 1}};
    int32_t r;
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 6, s, &r));
    tt_section c[1] = {{{0, 0, -1}, 0.5}}; /* a zero-length child */
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, r, 1, c, NULL));
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    for (size_t i = 0; i < 3 * m.point_count; i++)
        CHECK(isfinite(m.points[i]));
    CHECK(isfinite(st.max_twist_deg));
    CHECK_EQ(st.vertices, 4 * st.slabs + 4);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A chain of 10^6 joints: no recursion on the C stack. */
TEST(tile_chain_of_a_million_joints)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t p = root(ctx, t, O, Z_, 2, 1.0);
    const size_t n = 1000000;
    for (size_t i = 0; i < n; i++) {
        tt_section s = {{0.3 * sin(i * 0.01), 0.3 * cos(i * 0.013) - 0.3, 2.0 + (double)i}, 0.5};
        CHECK_OK(ctx, tt_tree_add_segment(ctx, t, p, 1, &s, &p));
    }
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    CHECK_EQ(st.chains, n);
    CHECK_EQ(st.joints, n);
    CHECK_EQ(st.tilejoint_visits, 4 * n);
    CHECK_EQ(st.vertices, 4 * (n + 1) + 4);
    CHECK_EQ(st.quads, 4 * (n + 1));
    tt_mesh_report rep;
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &rep));
    CHECK(rep.oriented);
    CHECK_EQ(rep.euler, 0);
    CHECK_EQ(rep.boundary_loops, 2);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* >= 10,000 seeded random trees: every base mesh is a 2-manifold with the
 * counting rules; options vary with the seed. */
TEST(tile_random_trees_are_manifold)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    size_t backward = 0, branches = 0, zeros = 0, chains = 0;
    for (uint64_t seed = 1; seed <= 10000; seed++) {
        tt_random_tree_options o;
        tt_random_tree_options_default(&o);
        o.seed = seed;
        o.target_slabs = 5 + seed % 120;
        o.roots = 1 + (seed % 7 == 0) * (seed % 3);
        o.max_children = 2 + (unsigned)(seed % 7);     /* up to 8 */
        o.backward_probability = (seed % 5) * 0.1;      /* up to 0.4 */
        o.chain_probability = (seed % 4) * 0.1;
        o.same_quadrant_probability = (seed % 6) * 0.12;
        o.one_slab_probability = (seed % 3) * 0.25;
        o.max_segment_slabs = seed % 11 == 0 ? 60 : 8;   /* some long curved segments */
        o.curvature_deg = seed % 11 == 0 ? 20 : 8;
        o.depth_first = (int)(seed % 2);
        tt_tree *t;
        CHECK_OK(ctx, tt_tree_random(ctx, &o, &t));
        CHECK_EQ(tt_tree_slab_count(t), o.target_slabs);
        CHECK_EQ(tt_tree_component_count(t), o.roots);
        int bad = verify(ctx, t, (tt_straightest)(seed % 3), &m, &st);
        CHECK_MSG(!bad, "random tree seed %llu", (unsigned long long)seed);
        backward += st.backward;
        branches += st.branches;
        zeros += st.all_backward_joints;
        chains += st.chains;
        tt_tree_destroy(t);
    }
    fprintf(stderr, "backward %zu branches %zu all-backward %zu chains %zu\n", backward, branches,
            zeros, chains);
    /* the generator did cover the odd cases */
    CHECK(backward > 1000 && branches > 10000 && zeros > 10 && chains > 1000);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* Siblings the generator puts into one quadrant are nearly parallel, never
 * the same tube: two children along the parent's axis used to be clamped to
 * the same direction, and a one-slab pair of them tiled into a zero-area quad
 * (seed 1113, 1231 slabs, depth-first, straightest by diameter). */
TEST(random_tree_siblings_distinct)
{
    tt_context *ctx = tt_context_create(NULL);
    size_t pairs = 0;
    for (uint64_t seed = 1; seed <= 1500; seed++) {
        tt_random_tree_options o;
        tt_random_tree_options_default(&o);
        o.seed = seed;
        o.target_slabs = 1231;
        o.same_quadrant_probability = 0.15 + (seed % 4) * 0.2;
        o.depth_first = (int)(seed % 2);
        if (seed == 1500)
            o.seed = 1113, o.same_quadrant_probability = 0.15, o.depth_first = 1;
        tt_tree *t;
        CHECK_OK(ctx, tt_tree_random(ctx, &o, &t));
        const tt_segment *s = tt_tree_segments(t);
        const tt_section *x = tt_tree_sections(t);
        for (size_t p = 0; p < tt_tree_segment_count(t); p++)
            for (int32_t a = s[p].first_child; a >= 0; a = s[a].next_sibling)
                for (int32_t b = s[a].next_sibling; b >= 0; b = s[b].next_sibling) {
                    const double *ca = x[s[a].first + 1].c, *cb = x[s[b].first + 1].c;
                    double d = fabs(ca[0] - cb[0]) + fabs(ca[1] - cb[1]) + fabs(ca[2] - cb[2]);
                    CHECK_MSG(d > 1e-9, "seed %llu: siblings %d and %d start alike",
                              (unsigned long long)seed, (int)a, (int)b);
                    pairs++;
                }
        if (seed == 1500) {
            tt_mesh m;
            tt_mesh_init(&m);
            tt_tile_stats st;
            int bad = verify(ctx, t, TT_STRAIGHTEST_DIAMETER, &m, &st);
            tt_mesh_free(&m);
            CHECK_MSG(!bad, "seed 1113 tiled by diameter");
        }
        tt_tree_destroy(t);
    }
    CHECK(pairs > 100000);
    tt_context_destroy(ctx);
    return 0;
}

TEST(random_tree_deterministic)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_random_tree_options o;
    tt_random_tree_options_default(&o);
    o.seed = 42;
    o.target_slabs = 5000;
    tt_tree *a, *b;
    CHECK_OK(ctx, tt_tree_random(ctx, &o, &a));
    CHECK_OK(ctx, tt_tree_random(ctx, &o, &b));
    CHECK_EQ(tt_tree_section_count(a), tt_tree_section_count(b));
    CHECK(memcmp(tt_tree_sections(a), tt_tree_sections(b),
                 tt_tree_section_count(a) * sizeof(tt_section)) == 0);
    size_t maxk = 0;
    for (size_t s = 0; s < tt_tree_segment_count(a); s++) {
        size_t k = 0;
        for (int32_t c = tt_tree_segments(a)[s].first_child; c >= 0;
             c = tt_tree_segments(a)[c].next_sibling)
            k++;
        if (k > maxk)
            maxk = k;
    }
    CHECK(maxk >= 3);
    tt_tree_destroy(b);
    o.seed = 43;
    CHECK_OK(ctx, tt_tree_random(ctx, &o, &b));
    CHECK(tt_tree_section_count(a) != tt_tree_section_count(b) ||
          memcmp(tt_tree_sections(a), tt_tree_sections(b),
                 tt_tree_section_count(a) * sizeof(tt_section)) != 0);
    o.roots = 0;
    tt_tree *c = NULL;
    CHECK_EQ(tt_tree_random(ctx, &o, &c), TT_ERR_USAGE);
    CHECK(c == NULL);
    tt_tree_destroy(a);
    tt_tree_destroy(b);
    tt_context_destroy(ctx);
    return 0;
}

/* The transition patch (the quad written into the host's slot, emitted
 * before the child's other quads) is the crotch: modify(k) = (k+2) mod 4
 * puts it on the host's far ring (B) for a forward child, (5-k) mod 4 on
 * its near ring (A) for a backward one. */
TEST(tile_transition_patch_is_the_crotch)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0); /* rings 0..3: ids 0..15, J = 12..15 */
    double d[3];
    int32_t s = child(ctx, t, r, Z_, 3, 0.9); /* straightest: N ring = 20..23 (after b's X) */
    polar(45, 30, d);
    int32_t f = child(ctx, t, r, d, 3, 0.4); /* forward branch */
    polar(120, 200, d);
    int32_t b = child(ctx, t, r, d, 3, 0.4); /* backward branch: host ring A = 8..11 */
    (void)s;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    CHECK_EQ(st.backward, 1);
    for (int pass = 0; pass < 2; pass++) {
        int32_t seg = pass ? b : f;
        uint32_t lo = pass ? 8 : 20;
        size_t first = m.face_count;
        for (size_t i = 0; i < m.face_count; i++)
            if (m.face_segment[i] == seg) {
                first = i;
                break;
            }
        CHECK(first < m.face_count);
        int on = 0;
        for (int k = 0; k < 4; k++)
            on += m.faces[4 * first + k] >= lo && m.faces[4 * first + k] < lo + 4;
        CHECK_MSG(on == 2, "transition patch of segment %d has %d corners on ring %u", seg, on, lo);
    }
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* Across a joint the squares J -> N are minimally rotated: a straightest
 * child that leaves at an angle and bends out of the plane adds no twist. */
TEST(tile_twist_small_across_joints)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t;
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    int32_t r = root(ctx, t, O, Z_, 4, 1.0);
    tt_section s[4];
    const double *j = end_of(t, r);
    double pts[4][3] = {{1.0, 0, 1.0}, {1.6, 0.8, 1.6}, {1.8, 1.9, 2.0}, {1.7, 3.0, 2.2}};
    for (int i = 0; i < 4; i++) {
        for (int k = 0; k < 3; k++)
            s[i].c[k] = j[k] + pts[i][k];
        s[i].r = 0.8;
    }
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, r, 4, s, NULL));
    double d[3];
    polar(60, 200, d);
    child(ctx, t, r, d, 3, 0.5);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_stats st;
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, &st));
    CHECK_EQ(st.branches, 1);
    CHECK_MSG(st.max_twist_deg < 3.0, "max twist %.2f deg", st.max_twist_deg);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
