/* The radius-exact fit on the mesher floor alone (no OpenSubdiv): a Y tree's
 * base mesh tiled with its rings 15 % too wide is fitted onto the ideal
 * surface; bad calls are refused and leave the mesh as it came. */
#include "tt_test.h"
#include "tubetree/fit.h"

#include <stdlib.h>
#include <string.h>

/* A root of 12 points along +z and two children of 10 at +-30 degrees in
 * the x-z plane, 1 mm apart, radius 1 (children 0.8). */
static tt_tree *y_tree(tt_context *ctx)
{
    enum { R = 12, C = 10, N = R + 2 * C };
    double xyz[3 * N], rad[N];
    int64_t parent[N];
    for (int i = 0; i < R; i++) {
        xyz[3 * i] = 0, xyz[3 * i + 1] = 0, xyz[3 * i + 2] = i;
        rad[i] = 1.0, parent[i] = i - 1;
    }
    for (int b = 0; b < 2; b++)
        for (int j = 0; j < C; j++) {
            int i = R + b * C + j;
            double s = (b ? -0.5 : 0.5), c = 0.8660254037844386;
            xyz[3 * i] = (j + 1) * s, xyz[3 * i + 1] = 0, xyz[3 * i + 2] = (R - 1) + (j + 1) * c;
            rad[i] = 0.8, parent[i] = j ? i - 1 : R - 1;
        }
    tt_tree *t = NULL;
    if (tt_tree_from_points(ctx, N, xyz, rad, parent, NULL, &t))
        return NULL;
    return t;
}

static int tiled(tt_context *ctx, const tt_tree *t, tt_mesh *m)
{
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = 1.15;
    tt_mesh_init(m);
    CHECK_OK(ctx, tt_tile(ctx, t, &to, m, NULL));
    CHECK_OK(ctx, tt_mesh_compute_normals(ctx, m));
    return 0;
}

TEST(fit_moves_base_mesh_onto_ideal)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK_MSG(t, "%s", tt_context_message(ctx));
    tt_mesh m;
    if (tiled(ctx, t, &m))
        return 1;
    tt_fidelity f0;
    CHECK_OK(ctx, tt_measure_fidelity(ctx, &m, t, TT_JOINT_ZONE, &f0));
    CHECK_MSG(f0.tube_p95 > 0.1, "tube p95 before the fit %.4f", f0.tube_p95);
    tt_fit_stats s;
    CHECK_OK(ctx, tt_fit_ideal(ctx, &m, t, NULL, &s));
    tt_fidelity f1;
    CHECK_OK(ctx, tt_measure_fidelity(ctx, &m, t, TT_JOINT_ZONE, &f1));
    printf("tube p95 %.4f -> %.4f, joint p95 %.4f -> %.4f, moved %zu of %zu, held %zu/%zu, "
           "unreached %zu\n", f0.tube_p95, f1.tube_p95, f0.joint_p95, f1.joint_p95,
           s.moved_vertices, m.point_count, s.folds_held, s.guard_held, s.unreached);
    CHECK_MSG(f1.tube_p95 < 0.01, "tube p95 after the fit %.4f", f1.tube_p95);
    CHECK(f1.joint_p95 < f0.joint_p95);
    CHECK(s.moved_vertices > m.point_count / 2 && s.moved_vertices <= m.point_count);
    CHECK_EQ(s.new_intersections, 0);
    /* the stats' fidelity is the same measure */
    CHECK_NEAR(s.before.tube_p95, f0.tube_p95, 1e-12);
    CHECK_NEAR(s.after.tube_p95, f1.tube_p95, 1e-12);
    CHECK_EQ(s.after.joint_vertices, f1.joint_vertices);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(fit_refuses_bad_calls)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK_MSG(t, "%s", tt_context_message(ctx));
    tt_mesh m;
    if (tiled(ctx, t, &m))
        return 1;
    size_t n = 3 * m.point_count;
    double *keep = malloc(n * sizeof *keep);
    CHECK(keep);
    memcpy(keep, m.points, n * sizeof *keep);
    tt_fit_options o;
    tt_fit_options_default(&o);
    o.relax = -1;
    CHECK_EQ(tt_fit_ideal(ctx, &m, t, &o, NULL), TT_ERR_USAGE);
    tt_fit_options_default(&o);
    o.blend_end = o.blend_start;
    CHECK_EQ(tt_fit_ideal(ctx, &m, t, &o, NULL), TT_ERR_USAGE);
    CHECK_EQ(tt_fit_ideal(ctx, &m, NULL, NULL, NULL), TT_ERR_USAGE);
    float *normals = m.normals;
    m.normals = NULL;
    CHECK_EQ(tt_fit_ideal(ctx, &m, t, NULL, NULL), TT_ERR_USAGE);
    CHECK(strstr(tt_context_message(ctx), "normals") != NULL);
    m.normals = normals;
    CHECK(memcmp(keep, m.points, n * sizeof *keep) == 0);
    /* defaults (opt NULL) equal tt_fit_options_default, stats optional */
    tt_mesh m2;
    if (tiled(ctx, t, &m2))
        return 1;
    tt_fit_options_default(&o);
    CHECK_OK(ctx, tt_fit_ideal(ctx, &m, t, NULL, NULL));
    CHECK_OK(ctx, tt_fit_ideal(ctx, &m2, t, &o, NULL));
    CHECK(memcmp(m.points, m2.points, n * sizeof *keep) == 0);
    CHECK(memcmp(keep, m.points, n * sizeof *keep) != 0);
    free(keep);
    tt_mesh_free(&m);
    tt_mesh_free(&m2);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
