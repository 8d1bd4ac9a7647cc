/* Mesh export (tt_export_mesh): round trips through VTK's own readers and a
 * glTF loader, the space conversion and the space strings of each format. */
#include "tt_test.h"
#include "tt_tube_fixture.h"
#include "tubetree/modules.h"

#include <stdlib.h>
#include <string.h>

/* A level-1 subdivided bent tube off the origin: quads, normals, segments. */
static void export_ring(void *user, unsigned i, double c[3], double *r)
{
    (void)user;
    c[0] = 100.25 + 0.3 * i * i, c[1] = -50.5, c[2] = 1200 + 4 * i;
    *r = 3;
}

static int make_mesh(tt_context *ctx, tt_mesh *out)
{
    tt_mesh base;
    tt_tube_fixture t = {4, 4, export_ring, NULL, 0, 1};
    if (tt_tube_fixture_build(ctx, &t, &base))
        return 1;
    for (size_t f = 0; f < base.face_count; f++)
        base.face_segment[f] = (int32_t)(f / 4); /* one segment per ring step */
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.level = 1;
    opt.fit = TT_FIT_NONE;
    int bad = tt_subdivide(ctx, &base, NULL, &opt, out, NULL) != TT_OK;
    tt_mesh_free(&base);
    return bad;
}

/* memmem is not C11 */
static const void *find_bytes(const void *hay, size_t n, const char *needle, size_t m)
{
    const unsigned char *h = hay;
    for (size_t i = 0; i + m <= n; i++)
        if (memcmp(h + i, needle, m) == 0)
            return h + i;
    return NULL;
}

static int same_faces(const tt_mesh *a, const tt_mesh *b)
{
    return a->face_size == b->face_size && a->face_count == b->face_count &&
           memcmp(a->faces, b->faces, (size_t)a->face_size * a->face_count * 4) == 0;
}

/* No "<name>.tmp-*" left beside the output. */
static int temp_left(void)
{
    return tt_test_run("ls -a '%s' | grep -q 'tmp-'", tt_test_tmpdir()) == 0;
}

TEST(export_vtp_vtk_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, r;
    tt_mesh_init(&m);
    tt_mesh_init(&r);
    CHECK(!make_mesh(ctx, &m));
    const char *names[] = {"s.vtp", "s.vtk"};
    for (int i = 0; i < 2; i++) {
        for (int ascii = 0; ascii <= 1; ascii++) {
            const char *path = tt_test_tmp(names[i]);
            tt_export_options opt;
            tt_export_options_default(&opt);
            opt.ascii = ascii;
            CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, &opt));
            char space[8] = "x";
            CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, space));
            CHECK_MSG(strcmp(space, "LPS") == 0, "%s: space \"%s\"", path, space);
            CHECK_EQ(r.point_count, m.point_count);
            CHECK(same_faces(&r, &m));
            for (size_t j = 0; j < 3 * m.point_count; j++)
                CHECK_NEAR(r.points[j], m.points[j], ascii ? 1e-9 * fabs(m.points[j]) : 0);
            CHECK(r.normals != NULL);
            for (size_t j = 0; j < 3 * m.point_count; j++)
                CHECK_NEAR(r.normals[j], m.normals[j], 1e-6);
        }
        /* triangles on request */
        tt_export_options opt;
        tt_export_options_default(&opt);
        opt.triangles = 1;
        const char *path = tt_test_tmp(names[i]);
        CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, &opt));
        CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, NULL));
        CHECK_EQ(r.face_size, 3);
        CHECK_EQ(r.face_count, 2 * m.face_count);
    }
    /* the legacy header line names the space, as 3D Slicer writes it */
    size_t size;
    char *text = tt_test_read_file(tt_test_tmp("s.vtk"), &size);
    CHECK(text != NULL);
    char *nl = strchr(text, '\n');
    CHECK(nl && strncmp(nl + 1, "tubetree", 8) == 0);
    char *nl2 = strchr(nl + 1, '\n');
    CHECK(nl2 && find_bytes(nl + 1, (size_t)(nl2 - nl), "SPACE=LPS", 9) != NULL);
    free(text);
    text = tt_test_read_file(tt_test_tmp("s.vtp"), &size);
    CHECK(text && strstr(text, "Name=\"SPACE\"") != NULL);
    free(text);
    CHECK(!temp_left());
    tt_mesh_free(&r);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* Index of the point of `m` at float position p, or -1. */
static long find_point(const tt_mesh *m, const double *p)
{
    for (size_t i = 0; i < m->point_count; i++)
        if ((float)m->points[3 * i] == (float)p[0] && (float)m->points[3 * i + 1] == (float)p[1] &&
            (float)m->points[3 * i + 2] == (float)p[2])
            return (long)i;
    return -1;
}

TEST(export_stl_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, tri, r;
    tt_mesh_init(&m);
    tt_mesh_init(&tri);
    tt_mesh_init(&r);
    CHECK(!make_mesh(ctx, &m));
    CHECK_OK(ctx, tt_mesh_triangulate(ctx, &m, &tri));
    const char *path = tt_test_tmp("s.stl");
    CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, NULL));
    size_t size;
    unsigned char *bytes = (unsigned char *)tt_test_read_file(path, &size);
    CHECK(bytes != NULL);
    CHECK_EQ(size, 84 + 50 * tri.face_count); /* binary STL */
    CHECK(find_bytes(bytes, 80, "SPACE=LPS", 9) != NULL);
    uint32_t n;
    memcpy(&n, bytes + 80, 4);
    CHECK_EQ(n, tri.face_count);
    free(bytes);
    char space[8];
    CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, space));
    CHECK(strcmp(space, "LPS") == 0);
    CHECK_EQ(r.face_size, 3);
    CHECK_EQ(r.face_count, tri.face_count);
    CHECK_EQ(r.point_count, tri.point_count); /* merged back to shared points */
    for (size_t f = 0; f < r.face_count; f++)
        for (int k = 0; k < 3; k++) {
            long i = find_point(&tri, &r.points[3 * r.faces[3 * f + k]]);
            CHECK_MSG(i == (long)tri.faces[3 * f + k], "face %zu corner %d: point %ld", f, k, i);
        }
    CHECK(!temp_left());
    tt_mesh_free(&r);
    tt_mesh_free(&tri);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(export_ras_negates_xy)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, r;
    tt_mesh_init(&m);
    tt_mesh_init(&r);
    CHECK(!make_mesh(ctx, &m));
    const char *names[] = {"ras.vtp", "ras.vtk", "ras.stl"};
    for (int i = 0; i < 3; i++) {
        tt_export_options opt;
        tt_export_options_default(&opt);
        opt.space = "RAS";
        const char *path = tt_test_tmp(names[i]);
        CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, &opt));
        char space[8];
        CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, space));
        CHECK_MSG(strcmp(space, "RAS") == 0, "%s: space \"%s\"", path, space);
        if (i < 2) {
            CHECK_EQ(r.point_count, m.point_count);
            CHECK(same_faces(&r, &m)); /* a rotation: orientation kept */
            for (size_t j = 0; j < m.point_count; j++) {
                CHECK_NEAR(r.points[3 * j], -m.points[3 * j], 1e-9);
                CHECK_NEAR(r.points[3 * j + 1], -m.points[3 * j + 1], 1e-9);
                CHECK_NEAR(r.points[3 * j + 2], m.points[3 * j + 2], 1e-9);
                CHECK_NEAR(r.normals[3 * j], -m.normals[3 * j], 1e-6);
                CHECK_NEAR(r.normals[3 * j + 2], m.normals[3 * j + 2], 1e-6);
            }
        } else {
            double q[3] = {-m.points[0], -m.points[1], m.points[2]};
            CHECK(find_point(&r, q) >= 0);
            double lps[3] = {m.points[0], m.points[1], m.points[2]};
            CHECK(find_point(&r, lps) < 0);
        }
    }
    tt_export_options opt;
    tt_export_options_default(&opt);
    opt.space = "XYZ";
    CHECK_EQ(tt_export_mesh(ctx, &m, tt_test_tmp("bad.vtp"), &opt), TT_ERR_USAGE);
    CHECK(strstr(tt_context_message(ctx), "XYZ") != NULL);
    tt_mesh_free(&r);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(export_glb_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, tri, r;
    tt_mesh_init(&m);
    tt_mesh_init(&tri);
    tt_mesh_init(&r);
    CHECK(!make_mesh(ctx, &m));
    CHECK_OK(ctx, tt_mesh_triangulate(ctx, &m, &tri));
    const char *path = tt_test_tmp("s.glb");
    CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, NULL));
    size_t size;
    unsigned char *b = (unsigned char *)tt_test_read_file(path, &size);
    CHECK(b && size > 28 && memcmp(b, "glTF", 4) == 0);
    uint32_t u[5];
    memcpy(u, b, sizeof u);
    CHECK_EQ(u[1], 2);
    CHECK_EQ(u[2], size);
    CHECK_EQ(u[3] % 4, 0);
    CHECK(find_bytes(b + 20, u[3], "\"min\"", 5) && find_bytes(b + 20, u[3], "\"max\"", 5));
    CHECK(find_bytes(b + 20, u[3], "\"source_space\":\"LPS\"", 20) != NULL);
    /* the forward transform, read from the BIN chunk: metres, +Y = S, +Z = A */
    const unsigned char *bin = b + 20 + u[3] + 8;
    float g[3];
    memcpy(g, bin, sizeof g);
    CHECK_NEAR(g[0], m.points[0] / 1000, 1e-7);
    CHECK_NEAR(g[1], m.points[2] / 1000, 1e-7);
    CHECK_NEAR(g[2], -m.points[1] / 1000, 1e-7);
    free(b);
    char space[8];
    CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, space));
    CHECK(strcmp(space, "LPS") == 0);
    CHECK_EQ(r.point_count, tri.point_count);
    CHECK(same_faces(&r, &tri));
    for (size_t j = 0; j < 3 * tri.point_count; j++)
        CHECK_NEAR(r.points[j], tri.points[j], 2e-4); /* float32 metres: ~0.1 um */
    CHECK(r.normals != NULL);
    for (size_t j = 0; j < 3 * tri.point_count; j++)
        CHECK_NEAR(r.normals[j], tri.normals[j], 1e-6);
    tt_mesh_free(&r);
    tt_mesh_free(&tri);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* An independent glTF loader: assimp (Debian assimp-utils) must import the
 * file with the same numbers of vertices and triangles. */
TEST(export_glb_assimp_loads)
{
    if (tt_test_run("command -v assimp >/dev/null 2>&1") != 0)
        SKIP("assimp not installed (apt-get install assimp-utils; see apps/install-deps.sh)");
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK(!make_mesh(ctx, &m));
    const char *path = tt_test_tmp("a.glb"), *log = tt_test_tmp("assimp.txt");
    CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, NULL));
    CHECK_EQ(tt_test_run("assimp info '%s' > '%s' 2>&1", path, log), 0);
    size_t size;
    char *text = tt_test_read_file(log, &size);
    CHECK(text != NULL);
    char want[64];
    snprintf(want, sizeof want, "Vertices:  %zu", m.point_count);
    const char *v = strstr(text, "Vertices:");
    const char *f = strstr(text, "Faces:");
    CHECK_MSG(v && f, "assimp output: %s", text);
    CHECK_EQ(strtoul(v + 9, NULL, 10), m.point_count);
    CHECK_EQ(strtoul(f + 6, NULL, 10), 2 * m.face_count);
    free(text);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(export_rejects_and_leaves_nothing)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK(!make_mesh(ctx, &m));
    CHECK_EQ(tt_export_mesh(ctx, &m, tt_test_tmp("x.docx"), NULL), TT_ERR_USAGE);
    CHECK(strstr(tt_context_message(ctx), "x.docx") != NULL);
    const char *exts[] = {"vtp", "vtk", "stl", "glb"};
    for (int i = 0; i < 4; i++) {
        char path[600];
        snprintf(path, sizeof path, "%s/missing-dir/out.%s", tt_test_tmpdir(), exts[i]);
        CHECK_MSG(tt_export_mesh(ctx, &m, path, NULL) != TT_OK, "%s written", path);
        CHECK(!tt_test_file_exists(path));
    }
    CHECK(!temp_left());
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* .obj/.ply go through mesher's writer: quads kept (or split), space comment. */
TEST(export_obj_ply_space)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m, r;
    tt_mesh_init(&m);
    tt_mesh_init(&r);
    CHECK(!make_mesh(ctx, &m));
    const char *names[] = {"s.obj", "s.ply"};
    for (int i = 0; i < 2; i++)
        for (int ras = 0; ras <= 1; ras++) {
            tt_export_options opt;
            tt_export_options_default(&opt);
            opt.space = ras ? "RAS" : "LPS";
            const char *path = tt_test_tmp(names[i]);
            CHECK_OK(ctx, tt_export_mesh(ctx, &m, path, &opt));
            char space[8];
            CHECK_OK(ctx, tt_import_mesh(ctx, path, &r, space));
            CHECK_MSG(strcmp(space, opt.space) == 0, "%s: space \"%s\"", path, space);
            CHECK_EQ(r.point_count, m.point_count);
            CHECK(same_faces(&r, &m));
            double sx = ras ? -1 : 1;
            for (size_t j = 0; j < m.point_count; j++) {
                CHECK_NEAR(r.points[3 * j], sx * m.points[3 * j], 1e-4);
                CHECK_NEAR(r.points[3 * j + 1], sx * m.points[3 * j + 1], 1e-4);
                CHECK_NEAR(r.points[3 * j + 2], m.points[3 * j + 2], 1e-4);
            }
        }
    tt_export_options opt;
    tt_export_options_default(&opt);
    opt.triangles = 1;
    CHECK_OK(ctx, tt_export_mesh(ctx, &m, tt_test_tmp("t.ply"), &opt));
    CHECK_OK(ctx, tt_import_mesh(ctx, tt_test_tmp("t.ply"), &r, NULL));
    CHECK_EQ(r.face_size, 3);
    CHECK_EQ(r.face_count, 2 * m.face_count);
    tt_mesh_free(&r);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
