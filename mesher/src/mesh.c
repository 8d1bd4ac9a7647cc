/* tt_mesh: a caller-owned struct of points and faces. */
#include "tubetree/mesher.h"

#include <string.h>

void tt_mesh_init(tt_mesh *m)
{
    memset(m, 0, sizeof *m);
    m->face_size = 4;
}

void tt_mesh_free(tt_mesh *m)
{
    if (!m)
        return;
    if (m->ctx_) {
        tt_free(m->ctx_, m->points);
        tt_free(m->ctx_, m->faces);
        tt_free(m->ctx_, m->normals);
        tt_free(m->ctx_, m->face_segment);
    }
    tt_mesh_init(m);
}

static int regrow(tt_context *ctx, void **p, size_t count, size_t elem)
{
    if (count == 0)
        return 1;
    if (count > SIZE_MAX / elem)
        return 0;
    void *q = tt_realloc(ctx, *p, count * elem);
    if (!q)
        return 0;
    *p = q;
    return 1;
}

tt_status tt_mesh_reserve(tt_context *ctx, tt_mesh *m, size_t points, size_t faces,
                          unsigned face_size, int with_normals, int with_face_segment)
{
    if (face_size != 3 && face_size != 4)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_reserve: face_size must be 3 or 4");
    if (m->ctx_ && m->ctx_ != ctx)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_reserve: mesh belongs to another context");
    if (faces > tt_context_limit(ctx, TT_LIMIT_MESH_FACES))
        return tt_error(ctx, TT_ERR_LIMIT, "a mesh of %zu faces exceeds the limit of %llu", faces,
                        (unsigned long long)tt_context_limit(ctx, TT_LIMIT_MESH_FACES));
    if (points > UINT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "a mesh of %zu points exceeds 32-bit indices", points);
    m->ctx_ = ctx;
    if (m->face_count && m->face_size != face_size)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_reserve: cannot change face size of a filled mesh");
    m->face_size = face_size;
    size_t pc = points > m->point_capacity ? points : m->point_capacity;
    size_t fc = faces > m->face_capacity ? faces : m->face_capacity;
    if (!regrow(ctx, (void **)&m->points, pc, 3 * sizeof(double)) ||
        !regrow(ctx, (void **)&m->faces, fc, face_size * sizeof(uint32_t)) ||
        ((with_normals || m->normals) && !regrow(ctx, (void **)&m->normals, pc, 3 * sizeof(float))) ||
        ((with_face_segment || m->face_segment) &&
         !regrow(ctx, (void **)&m->face_segment, fc, sizeof(int32_t))))
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory for a mesh of %zu points and %zu faces",
                        points, faces);
    m->point_capacity = pc;
    m->face_capacity = fc;
    return TT_OK;
}

static double dist2(const double *a, const double *b)
{
    double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

tt_status tt_mesh_triangulate(tt_context *ctx, const tt_mesh *in, tt_mesh *out)
{
    if (in == out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_triangulate: in and out must differ");
    size_t nf = in->face_size == 4 ? 2 * in->face_count : in->face_count;
    tt_mesh_free(out);
    tt_status st = tt_mesh_reserve(ctx, out, in->point_count, nf, 3, in->normals != NULL,
                                   in->face_segment != NULL);
    if (st) {
        tt_mesh_free(out); /* what was reserved before the failure */
        return st;
    }
    if (in->point_count) {
        memcpy(out->points, in->points, in->point_count * 3 * sizeof(double));
        if (in->normals)
            memcpy(out->normals, in->normals, in->point_count * 3 * sizeof(float));
    }
    out->point_count = in->point_count;
    size_t k = 0;
    for (size_t f = 0; f < in->face_count; f++) {
        const uint32_t *q = &in->faces[(size_t)in->face_size * f];
        if (in->face_size == 3) {
            memcpy(&out->faces[3 * k], q, 3 * sizeof *q);
            if (in->face_segment)
                out->face_segment[k] = in->face_segment[f];
            k++;
            continue;
        }
        const double *p = in->points;
        int diag02 = dist2(&p[3 * q[0]], &p[3 * q[2]]) <= dist2(&p[3 * q[1]], &p[3 * q[3]]);
        uint32_t *t = &out->faces[3 * k];
        if (diag02) {
            t[0] = q[0], t[1] = q[1], t[2] = q[2];
            t[3] = q[0], t[4] = q[2], t[5] = q[3];
        } else {
            t[0] = q[0], t[1] = q[1], t[2] = q[3];
            t[3] = q[1], t[4] = q[2], t[5] = q[3];
        }
        if (in->face_segment)
            out->face_segment[k] = out->face_segment[k + 1] = in->face_segment[f];
        k += 2;
    }
    out->face_count = k;
    return TT_OK;
}
