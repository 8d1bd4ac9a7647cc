/* The mesh checker: every property is shown to fail on a broken mesh. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <string.h>

/* unit cube, outward quads */
static const double cube_p[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
static const uint32_t cube_f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                      {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

static int make(tt_context *ctx, tt_mesh *m, size_t np, const double (*p)[3], size_t nf,
                const uint32_t (*f)[4])
{
    tt_mesh_free(m);
    if (tt_mesh_reserve(ctx, m, np, nf, 4, 0, 0))
        return 1;
    memcpy(m->points, p, np * sizeof *p);
    memcpy(m->faces, f, nf * sizeof *f);
    m->point_count = np;
    m->face_count = nf;
    return 0;
}

TEST(check_cube_and_open_tube)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    CHECK(!make(ctx, &m, 8, cube_p, 6, cube_f));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.edges, 12);
    CHECK_EQ(r.euler, 2);
    CHECK_EQ(r.components, 1);
    CHECK_EQ(r.boundary_loops, 0);
    CHECK(r.manifold && r.oriented && r.closed);
    CHECK_EQ(r.self_intersections_checked, 0);
    /* open tube: the four side faces; two boundary loops of 4 edges */
    CHECK(!make(ctx, &m, 8, cube_p, 4, cube_f + 2));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.boundary_edges, 8);
    CHECK_EQ(r.boundary_loops, 2);
    CHECK_EQ(r.euler, 0);
    CHECK(r.oriented && !r.closed);
    /* an unused vertex, a second component */
    double p2[17][3];
    memcpy(p2, cube_p, sizeof cube_p);
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 3; j++)
            p2[8 + i][j] = cube_p[i][j] + (j == 0 ? 5 : 0);
    p2[16][0] = p2[16][1] = p2[16][2] = 9;
    uint32_t f2[12][4];
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 4; j++)
            f2[i][j] = cube_f[i][j], f2[6 + i][j] = cube_f[i][j] + 8;
    CHECK(!make(ctx, &m, 17, p2, 12, f2));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.components, 2);
    CHECK_EQ(r.unused_vertices, 1);
    CHECK_EQ(r.euler, 4);
    CHECK(r.closed);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(check_flipped_face)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    uint32_t f[6][4];
    memcpy(f, cube_f, sizeof f);
    uint32_t t = f[1][1];
    f[1][1] = f[1][3], f[1][3] = t;
    CHECK(!make(ctx, &m, 8, cube_p, 6, f));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.misoriented_edges, 4);
    CHECK(r.manifold && !r.oriented && !r.closed);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(check_t_junction_edge)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    double p[10][3];
    memcpy(p, cube_p, sizeof cube_p);
    p[8][0] = 0.5, p[8][1] = -1, p[8][2] = 0;
    p[9][0] = 0.5, p[9][1] = -1, p[9][2] = 1;
    uint32_t f[7][4];
    memcpy(f, cube_f, sizeof cube_f);
    /* a fin on edge 0-4: that edge is in three faces */
    f[6][0] = 4, f[6][1] = 0, f[6][2] = 8, f[6][3] = 9;
    CHECK(!make(ctx, &m, 10, p, 7, f));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.nonmanifold_edges, 1);
    CHECK(!r.manifold && !r.oriented && !r.closed);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(check_bowtie_vertex)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    const double p[7][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {-1, 0, 0}, {-1, -1, 0}, {0, -1, 0}};
    const uint32_t f[2][4] = {{0, 1, 2, 3}, {0, 4, 5, 6}}; /* share vertex 0 only */
    CHECK(!make(ctx, &m, 7, p, 2, f));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.nonmanifold_vertices, 1);
    CHECK_EQ(r.nonmanifold_edges, 0);
    CHECK_EQ(r.components, 2);
    CHECK(!r.manifold);
    /* joined along an edge instead: a single fan */
    const uint32_t g[2][4] = {{0, 1, 2, 3}, {0, 6, 5, 1}};
    const double q[7][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 0}, {1, -1, 0}, {0, -1, 0}};
    CHECK(!make(ctx, &m, 7, q, 2, g));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.nonmanifold_vertices, 0);
    CHECK_EQ(r.unused_vertices, 1);
    CHECK_EQ(r.components, 1);
    CHECK_EQ(r.boundary_loops, 1);
    CHECK(r.manifold && r.oriented);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(check_degenerate_faces_and_bad_indices)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    uint32_t f[6][4];
    memcpy(f, cube_f, sizeof f);
    f[0][1] = f[0][0]; /* repeated index */
    CHECK(!make(ctx, &m, 8, cube_p, 6, f));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.degenerate_faces, 1);
    CHECK(!r.manifold);
    /* zero area: four collinear points */
    const double p[4][3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    const uint32_t g[1][4] = {{0, 1, 2, 3}};
    CHECK(!make(ctx, &m, 4, p, 1, g));
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, NULL, &r));
    CHECK_EQ(r.degenerate_faces, 1);
    /* an index out of range is an error, not a report */
    const uint32_t h[1][4] = {{0, 1, 2, 7}};
    CHECK(!make(ctx, &m, 4, p, 1, h));
    CHECK_EQ(tt_mesh_check(ctx, &m, NULL, &r), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "face 0"));
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(check_self_intersection_hook)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_mesh_report r;
    const double p[8][3] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0},
                            {0, -2, -1}, {0, 2, -1}, {0, 2, 1}, {0, -2, 1}};
    const uint32_t f[2][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}};
    CHECK(!make(ctx, &m, 8, p, 2, f));
    tt_check_options o = {1};
    tt_status st = tt_mesh_check(ctx, &m, &o, &r);
    CHECK_OK(ctx, st);
    CHECK(r.self_intersections_checked);
    CHECK(r.self_intersections >= 1);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
