/* Allocation failures survived (mesher floor): the readers, tt_prepare and
 * tt_tile run with their Nth allocation failing, N = 1, 2, ... (see
 * alloc_fixture.h): every run ends TT_OK or TT_ERR_NOMEM, nothing leaks. */
#include "alloc_fixture.h"

#include "tubetree/mesher.h"

static tt_status op_swc_read(tt_context *ctx, void *user, int *bad)
{
    (void)bad;
    tt_tree *t = NULL;
    tt_status st = tt_swc_read(ctx, user, &t);
    if (st == TT_OK && tt_tree_segment_count(t) != 3)
        *bad = 1, fprintf(stderr, "wrong tree\n");
    if (st != TT_OK && t)
        *bad = 1, fprintf(stderr, "a tree is returned on failure\n");
    tt_tree_destroy(t);
    return st;
}

TEST(alloc_failure_swc_reader)
{
    CHECK(!alloc_failure_loop("tt_swc_read y_bifurcation.swc", op_swc_read,
                              (void *)tt_test_src("tests/data/swc/y_bifurcation.swc"), 100000));
    return 0;
}

static tt_status op_tre_read(tt_context *ctx, void *user, int *bad)
{
    tt_tree *t = NULL;
    tt_status st = tt_tre_read(ctx, user, &t);
    if (st != TT_OK && t)
        *bad = 1, fprintf(stderr, "a tree is returned on failure\n");
    tt_tree_destroy(t);
    return st;
}

TEST(alloc_failure_tre_reader)
{
    CHECK(!alloc_failure_loop("tt_tre_read example.tre", op_tre_read,
                              (void *)tt_test_src("tests/data/tre/example.tre"), 100000));
    return 0;
}

static tt_status op_mesh_read(tt_context *ctx, void *user, int *bad)
{
    tt_mesh m;
    tt_mesh_init(&m);
    tt_status st = tt_mesh_read(ctx, user, &m);
    if (st == TT_OK && m.face_count == 0)
        *bad = 1, fprintf(stderr, "no faces\n");
    tt_mesh_free(&m);
    return st;
}

TEST(alloc_failure_mesh_reader)
{
    static const char *files[] = {"cube_quads.obj", "cube_mixed.obj", "cube_quads_le.ply",
                                  "cube_quads_be.ply", "cube_tris_ascii.ply"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char rel[256], what[300];
        snprintf(rel, sizeof rel, "tests/data/mesh/%s", files[i]);
        snprintf(what, sizeof what, "tt_mesh_read %s", files[i]);
        CHECK(!alloc_failure_loop(what, op_mesh_read, (void *)tt_test_src(rel), 100000));
    }
    return 0;
}

/* A small tree read with the standard allocator (outside the loop). */
static tt_tree *small_tree(tt_context *ctx, const char *file)
{
    tt_tree *t = NULL;
    char rel[256];
    snprintf(rel, sizeof rel, "tests/data/swc/%s", file);
    if (tt_swc_read(ctx, tt_test_src(rel), &t))
        fprintf(stderr, "%s\n", tt_context_message(ctx));
    return t;
}

static tt_status op_prepare(tt_context *ctx, void *user, int *bad)
{
    tt_tree *out = NULL, *target = NULL;
    tt_prepare_stats stats;
    tt_status st = tt_prepare_with_target(ctx, user, NULL, &out, &target, &stats);
    if (st != TT_OK && (out || target))
        *bad = 1, fprintf(stderr, "trees returned on failure\n");
    tt_tree_destroy(out);
    tt_tree_destroy(target);
    return st;
}

TEST(alloc_failure_prepare)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = small_tree(ctx, "y_bifurcation.swc");
    CHECK(t);
    int r = alloc_failure_loop("tt_prepare_with_target y_bifurcation.swc", op_prepare, t, 400);
    tt_tree_destroy(t);
    t = small_tree(ctx, "trifurcation.swc");
    CHECK(t);
    r |= alloc_failure_loop("tt_prepare_with_target trifurcation.swc", op_prepare, t, 400);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    CHECK(!r);
    return 0;
}

static tt_status op_tile(tt_context *ctx, void *user, int *bad)
{
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_options o;
    tt_tile_options_default(&o);
    o.caps = 1;
    tt_status st = tt_tile(ctx, user, &o, &m, NULL);
    if (st != TT_OK && m.face_count)
        *bad = 1, fprintf(stderr, "faces left on failure\n");
    tt_mesh_free(&m);
    return st;
}

TEST(alloc_failure_tile)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = small_tree(ctx, "trifurcation.swc");
    CHECK(t);
    int r = alloc_failure_loop("tt_tile trifurcation.swc", op_tile, t, 100000);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    CHECK(!r);
    return 0;
}
