/* OBJ and PLY: write -> read round trips (binary and ascii, quads and
 * triangles, with and without normals), the header comments, reading the
 * seed files (relative indices, big-endian doubles, mixed face sizes), and
 * refusing broken files without large allocations; atomic output. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *mesh_file(const char *name)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s%s", tt_test_src("tests/data/mesh/"), name);
    return buf;
}

/* A closed tube-like torus of n x m quads with outward normals. */
static int make_torus(tt_context *ctx, tt_mesh *m, unsigned n, unsigned k, int normals)
{
    tt_mesh_init(m);
    if (tt_mesh_reserve(ctx, m, (size_t)n * k, (size_t)n * k, 4, normals, 0))
        return 0;
    const double R = 30, r = 4.25;
    for (unsigned i = 0; i < n; i++)
        for (unsigned j = 0; j < k; j++) {
            double u = 2 * M_PI * i / n, v = 2 * M_PI * j / k;
            double *p = &m->points[3 * ((size_t)i * k + j)];
            p[0] = (R + r * cos(v)) * cos(u) - 101.3;
            p[1] = (R + r * cos(v)) * sin(u) + 0.1;
            p[2] = r * sin(v) + 1.0 / 3;
            if (normals) {
                float *q = &m->normals[3 * ((size_t)i * k + j)];
                q[0] = (float)(cos(v) * cos(u));
                q[1] = (float)(cos(v) * sin(u));
                q[2] = (float)sin(v);
            }
            uint32_t *f = &m->faces[4 * ((size_t)i * k + j)];
            unsigned i1 = (i + 1) % n, j1 = (j + 1) % k;
            f[0] = i * k + j;
            f[1] = i1 * k + j;
            f[2] = i1 * k + j1;
            f[3] = i * k + j1;
        }
    m->point_count = m->face_count = (size_t)n * k;
    return 1;
}

/* b must equal a in float precision (what the files hold). */
static int same_mesh(const tt_mesh *a, const tt_mesh *b, int normals)
{
    if (a->point_count != b->point_count || a->face_count != b->face_count ||
        a->face_size != b->face_size)
        return 0;
    for (size_t i = 0; i < 3 * a->point_count; i++)
        if ((float)b->points[i] != (float)a->points[i])
            return 0;
    if (memcmp(a->faces, b->faces, a->face_count * a->face_size * sizeof *a->faces))
        return 0;
    if (normals != (b->normals != NULL))
        return 0;
    return !normals || !memcmp(a->normals, b->normals, 3 * a->point_count * sizeof(float));
}

TEST(mesh_io_round_trips)
{
    tt_context *ctx = tt_context_create(NULL);
    const char *dir = tt_test_tmpdir();
    for (int normals = 0; normals <= 1; normals++) {
        tt_mesh quads, tris, back;
        CHECK(make_torus(ctx, &quads, 24, 8, normals));
        tt_mesh_init(&tris);
        tt_mesh_init(&back);
        CHECK_OK(ctx, tt_mesh_triangulate(ctx, &quads, &tris));
        const char *names[] = {"m.obj", "m.ply", "ma.ply", "M.OBJ"};
        for (int f = 0; f < 4; f++)
            for (int tri = 0; tri <= 1; tri++) {
                char path[4200];
                snprintf(path, sizeof path, "%s/%s", dir, names[f]);
                tt_write_options opt = {0};
                opt.ascii = f == 2;
                opt.triangles = tri;
                CHECK_OK(ctx, tt_mesh_write(ctx, &quads, path, &opt));
                CHECK_OK(ctx, tt_mesh_read(ctx, path, &back));
                CHECK_MSG(same_mesh(tri ? &tris : &quads, &back, normals),
                          "%s (triangles %d, normals %d) changed on a round trip", names[f], tri,
                          normals);
                CHECK_EQ(tt_warning_count(ctx), 0);
            }
        tt_mesh_free(&quads);
        tt_mesh_free(&tris);
        tt_mesh_free(&back);
    }
    tt_context_destroy(ctx);
    return 0;
}

TEST(mesh_io_comments_and_format)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    CHECK(make_torus(ctx, &m, 6, 4, 0));
    char path[4200];
    const char *exts[] = {"obj", "ply"};
    for (int e = 0; e < 2; e++) {
        snprintf(path, sizeof path, "%s/c.%s", tt_test_tmpdir(), exts[e]);
        tt_write_options opt = {0};
        opt.comment = "made from study 42\nsecond line";
        opt.ascii = 1;
        CHECK_OK(ctx, tt_mesh_write(ctx, &m, path, &opt));
        char *text = tt_test_read_file(path, NULL);
        CHECK(text);
        const char *c = e ? "comment " : "# ";
        char want[128];
        snprintf(want, sizeof want, "%sSPACE=LPS\n%smade from study 42\n%ssecond line\n", c, c, c);
        CHECK_MSG(strstr(text, want), "%s lacks the comments:\n%s", path, text);
        if (e)
            CHECK(strstr(text, "property list uchar int vertex_indices\n"));
        else
            CHECK(strstr(text, "\nf 1 5 6 2\n"));
        free(text);
        opt.space = "RAS";
        opt.ascii = 0;
        CHECK_OK(ctx, tt_mesh_write(ctx, &m, path, &opt));
        text = tt_test_read_file(path, NULL);
        snprintf(want, sizeof want, "%sSPACE=RAS\n", c);
        CHECK(strstr(text, want));
        if (e)
            CHECK(strncmp(text, "ply\nformat binary_little_endian 1.0\n", 36) == 0);
        free(text);
    }
    /* unknown extension */
    snprintf(path, sizeof path, "%s/c.stl", tt_test_tmpdir());
    CHECK_EQ(tt_mesh_write(ctx, &m, path, NULL), TT_ERR_UNSUPPORTED);
    CHECK(strstr(tt_context_message(ctx), "c.stl: unknown mesh file extension"));
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(mesh_io_reads_seed_files)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh ref, m;
    tt_mesh_init(&ref);
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_mesh_read(ctx, mesh_file("cube_quads.obj"), &ref));
    CHECK_EQ(ref.point_count, 8);
    CHECK_EQ(ref.face_count, 6);
    CHECK_EQ(ref.face_size, 4);
    const char *same[] = {"cube_relative.obj", "cube_quads_le.ply", "cube_quads_be.ply"};
    for (int i = 0; i < 3; i++) {
        CHECK_OK(ctx, tt_mesh_read(ctx, mesh_file(same[i]), &m));
        CHECK_MSG(same_mesh(&ref, &m, 0), "%s differs from cube_quads.obj", same[i]);
    }
    CHECK_EQ(tt_warning_count(ctx), 0);
    /* ascii triangles */
    CHECK_OK(ctx, tt_mesh_read(ctx, mesh_file("cube_tris_ascii.ply"), &m));
    CHECK_EQ(m.face_size, 3);
    CHECK_EQ(m.face_count, 12);
    /* mixed sizes: fan-triangulated, said in a warning */
    CHECK_OK(ctx, tt_mesh_read(ctx, mesh_file("cube_mixed.obj"), &m));
    CHECK_EQ(m.face_size, 3);
    CHECK_EQ(m.face_count, 12);
    CHECK_EQ(tt_warning_count(ctx), 1);
    CHECK(strstr(tt_warning(ctx, 0), "fan-triangulated"));
    tt_mesh_free(&ref);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* An allocator that refuses any single block above `cap` bytes. */
typedef struct capped {
    size_t cap, largest;
    int refused;
} capped;

static void *cap_alloc(void *u, size_t n)
{
    capped *c = u;
    c->largest = n > c->largest ? n : c->largest;
    if (n > c->cap) {
        c->refused = 1;
        return NULL;
    }
    return malloc(n);
}
static void *cap_realloc(void *u, void *p, size_t n)
{
    capped *c = u;
    c->largest = n > c->largest ? n : c->largest;
    if (n > c->cap) {
        c->refused = 1;
        return NULL;
    }
    return realloc(p, n);
}
static void cap_free(void *u, void *p) { (void)u, free(p); }

typedef struct broken_mesh {
    const char *file;
    tt_status status;
    const char *where; /* message prefix after the path: ":5: " or ": " */
    const char *words;
} broken_mesh;

static const broken_mesh broken_meshes[] = {
    {"broken_overdeclared.ply", TT_ERR_PARSE, ": ", "declares 1000000000 vertex records"},
    {"broken_overdeclared_ascii.ply", TT_ERR_PARSE, ": ", "declares 100 vertex records"},
    {"broken_truncated.ply", TT_ERR_PARSE, ": ", "6 face records"},
    {"broken_truncated_end.ply", TT_ERR_PARSE, ": ", "face 5 declares a list of 4 values, more than"},
    {"broken_huge_list.ply", TT_ERR_PARSE, ": ", "face 0 declares a list of 2147483647 values"},
    {"broken_garbage.ply", TT_ERR_PARSE, ":3: ", "binary data"},
    {"broken_nan.ply", TT_ERR_INVALID, ":11: ", "coordinate y is not finite"},
    {"broken_index.obj", TT_ERR_INVALID, ":5: ", "vertex index 4 is beyond the 3 vertices"},
    {"broken_zero_index.obj", TT_ERR_PARSE, ":4: ", "vertex index 0"},
    {"broken_nonnumeric.obj", TT_ERR_PARSE, ":2: ", "'zero' in 'v' is not a number"},
    {"cube_quads.stl", TT_ERR_UNSUPPORTED, ": ", "unknown mesh file extension"},
    {"missing.ply", TT_ERR_IO, ": ", "cannot open"},
};

TEST(mesh_io_refuses_broken_files)
{
    capped c = {(size_t)8 << 20, 0, 0}; /* nothing here needs a block of 8 MB */
    tt_allocator a = {cap_alloc, cap_realloc, cap_free, &c};
    tt_context *ctx = tt_context_create(&a);
    for (size_t i = 0; i < sizeof broken_meshes / sizeof broken_meshes[0]; i++) {
        const broken_mesh *b = &broken_meshes[i];
        tt_mesh m;
        tt_mesh_init(&m);
        const char *path = mesh_file(b->file);
        tt_status st = tt_mesh_read(ctx, path, &m);
        const char *msg = tt_context_message(ctx);
        CHECK_MSG(st == b->status, "%s: %s, expected %s (%s)", b->file, tt_status_name(st),
                  tt_status_name(b->status), msg);
        char want[4200];
        snprintf(want, sizeof want, "%s%s", path, b->where);
        CHECK_MSG(!strncmp(msg, want, strlen(want)) && strstr(msg, b->words),
                  "%s: message '%s' should start with '%s' and contain '%s'", b->file, msg, want,
                  b->words);
        CHECK_MSG(m.point_count == 0 && m.face_count == 0 && !m.points, "%s: mesh not empty", b->file);
        CHECK_MSG(!c.refused, "%s: tried to allocate a block of %zu bytes", b->file, c.largest);
    }
    tt_context_destroy(ctx);
    return 0;
}

TEST(mesh_io_failed_write_leaves_nothing)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    CHECK(make_torus(ctx, &m, 40, 8, 1));
    char path[4200];
    snprintf(path, sizeof path, "%s/no/such/dir/m.ply", tt_test_tmpdir());
    CHECK_EQ(tt_mesh_write(ctx, &m, path, NULL), TT_ERR_IO);
    CHECK(strstr(tt_context_message(ctx), "m.ply: cannot create"));
    /* over the output-size limit: refused, no file and no temporary left */
    tt_context_set_limit(ctx, TT_LIMIT_OUTPUT_BYTES, 1000);
    const char *names[] = {"m.ply", "m.obj"};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/%s", tt_test_tmpdir(), names[i]);
        CHECK_EQ(tt_mesh_write(ctx, &m, path, NULL), TT_ERR_LIMIT);
        CHECK(strstr(tt_context_message(ctx), "exceeds the limit of 1000 bytes"));
    }
    CHECK_EQ(tt_test_run("test -z \"$(ls -A '%s')\"", tt_test_tmpdir()), 0);
    /* an invalid mesh is refused before anything is written */
    tt_context_set_limit(ctx, TT_LIMIT_OUTPUT_BYTES, 1000000);
    m.faces[5] = 99999;
    snprintf(path, sizeof path, "%s/bad.obj", tt_test_tmpdir());
    CHECK_EQ(tt_mesh_write(ctx, &m, path, NULL), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "face 1 refers to point 99999"));
    CHECK(!tt_test_file_exists(path));
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

/* ascii files (OBJ, ascii PLY) hold the shortest decimals: every float, from
 * tiny to huge, subnormal and -0 included, must read back bit for bit. */
TEST(mesh_io_ascii_floats_exact)
{
    tt_context *ctx = tt_context_create(NULL);
    const size_t n = 60000;
    tt_mesh m, back;
    tt_mesh_init(&m);
    tt_mesh_init(&back);
    CHECK_OK(ctx, tt_mesh_reserve(ctx, &m, n, n / 3, 3, 1, 0));
    uint64_t x = 0x9E3779B97F4A7C15ull;
    for (size_t i = 0; i < 3 * n; i++) {
        float f, g;
        do { /* random bit patterns: every exponent and mantissa */
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            uint32_t u = (uint32_t)(x >> 16);
            memcpy(&f, &u, 4);
            memcpy(&g, (uint32_t[]){(uint32_t)x}, 4);
        } while (!isfinite(f) || fabsf(f) > 1e6f || !isfinite(g));
        m.points[i] = i % 7 == 0 ? (float)(i * 0.001 - 50) : f; /* plus plain mm values */
        m.normals[i] = i == 5 ? -0.0f : g;
    }
    for (size_t i = 0; i < 3 * (n / 3); i++)
        m.faces[i] = (uint32_t)i;
    m.point_count = n;
    m.face_count = n / 3;
    const char *names[] = {"f.obj", "f.ply"};
    for (int k = 0; k < 2; k++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", tt_test_tmpdir(), names[k]);
        tt_write_options opt = {0};
        opt.ascii = 1;
        CHECK_OK(ctx, tt_mesh_write(ctx, &m, path, &opt));
        CHECK_OK(ctx, tt_mesh_read(ctx, path, &back));
        CHECK_EQ(back.point_count, n);
        CHECK(back.normals);
        for (size_t i = 0; i < 3 * n; i++) {
            float a = (float)m.points[i], b = (float)back.points[i];
            CHECK_MSG(!memcmp(&a, &b, 4) && !memcmp(&m.normals[i], &back.normals[i], 4),
                      "%s: value %zu: %.9g/%.9g written, %.9g/%.9g read", names[k], i, a,
                      m.normals[i], b, back.normals[i]);
        }
    }
    tt_mesh_free(&m);
    tt_mesh_free(&back);
    tt_context_destroy(ctx);
    return 0;
}

/* The shipped Table 1 DS1 tree, tiled, through both formats: the counts of
 * Table 1 and an oriented open 2-manifold survive writing and reading. */
TEST(mesh_io_tiled_table1_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_swc_read(ctx, tt_test_src("tests/data/swc/table1_ds1.swc"), &t));
    tt_tile_options opt;
    tt_tile_options_default(&opt);
    tt_mesh m, back;
    tt_mesh_init(&m);
    tt_mesh_init(&back);
    tt_tile_stats stats;
    CHECK_OK(ctx, tt_tile(ctx, t, &opt, &m, &stats));
    CHECK_EQ(stats.vertices, 52);
    CHECK_EQ(stats.quads, 47);
    CHECK_EQ(stats.tilejoint_visits, 7);
    const char *names[] = {"ds1.ply", "ds1.obj"};
    for (int k = 0; k < 2; k++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", tt_test_tmpdir(), names[k]);
        CHECK_OK(ctx, tt_mesh_write(ctx, &m, path, NULL));
        CHECK_OK(ctx, tt_mesh_read(ctx, path, &back));
        CHECK_EQ(back.point_count, 52);
        CHECK_EQ(back.face_count, 47);
        CHECK_EQ(back.face_size, 4);
        tt_mesh_report rep;
        CHECK_OK(ctx, tt_mesh_check(ctx, &back, NULL, &rep));
        CHECK_MSG(rep.oriented && !rep.closed, "%s: not an oriented open 2-manifold", names[k]);
        CHECK_EQ(rep.boundary_loops, 3); /* root and two leaves */
        CHECK_EQ(rep.euler, 1 - 2);     /* 1 - L for L leaves */
    }
    tt_tree_destroy(t);

    /* the embedded example tree tiles into a clean surface: oriented, open
     * at its 8 leaves and the root, and no self-intersections */
    CHECK_OK(ctx, tt_tree_example(ctx, &t));
    CHECK_OK(ctx, tt_tile(ctx, t, &opt, &m, &stats));
    tt_check_options copt = {1};
    tt_mesh_report rep;
    CHECK_OK(ctx, tt_mesh_check(ctx, &m, &copt, &rep));
    CHECK(rep.oriented);
    CHECK_EQ(rep.boundary_loops, 9);
    CHECK_EQ(rep.self_intersections, 0);
    tt_mesh_free(&m);
    tt_mesh_free(&back);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
