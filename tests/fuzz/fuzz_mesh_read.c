/* PLY or OBJ (by the first bytes: "ply" -> .ply, else .obj) -> tt_mesh_read
 * -> tt_mesh_check; a mesh that reads has valid indices, writes and reads
 * back with the same counts. */
#include "fuzz_util.h"
#include "tubetree/mesher.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int ply = size >= 3 && !memcmp(data, "ply", 3);
    const char *in = fuzz_write(ply ? "in.ply" : "in.obj", data, size, 0);
    const char *out = fuzz_write(ply ? "out.ply" : "out.obj", NULL, 0, 1);
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_MESH_FACES, 1000000);
    tt_mesh m, b;
    tt_mesh_init(&m);
    tt_mesh_init(&b);
    tt_status st = tt_mesh_read(ctx, in, &m);
    if (st == TT_OK) {
        FUZZ_ASSERT(m.face_size == 3 || m.face_size == 4 || m.face_count == 0, "face size %u",
                    m.face_size);
        for (size_t i = 0; i < m.face_count * m.face_size; i++)
            FUZZ_ASSERT(m.faces[i] < m.point_count, "index %u of %zu", m.faces[i], m.point_count);
        tt_check_options co = {m.face_count <= 2000};
        tt_mesh_report rep;
        st = tt_mesh_check(ctx, &m, &co, &rep);
        FUZZ_ASSERT(st == TT_OK, "check: %s", tt_context_message(ctx));
        FUZZ_ASSERT(rep.faces == m.face_count, "report faces");
        FUZZ_ASSERT(!rep.closed || rep.boundary_edges == 0, "closed with boundary");
        st = tt_mesh_write(ctx, &m, out, NULL);
        FUZZ_ASSERT(st == TT_OK, "write: %s", tt_context_message(ctx));
        st = tt_mesh_read(ctx, out, &b);
        FUZZ_ASSERT(st == TT_OK, "read back: %s", tt_context_message(ctx));
        FUZZ_ASSERT(b.face_count == m.face_count && b.point_count == m.point_count,
                    "read back %zu/%zu vs %zu/%zu", b.point_count, b.face_count, m.point_count,
                    m.face_count);
    } else {
        FUZZ_ASSERT(!m.points && !m.point_count && !m.face_count, "error %d left a mesh", (int)st);
        FUZZ_ASSERT(tt_context_message(ctx)[0], "error %d without a message", (int)st);
    }
    tt_mesh_free(&b);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}
