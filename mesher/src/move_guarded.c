/* Moving a surface's points without new self-intersections (mesher.h,
 * tt_mesh_move_guarded): every point goes to its target; the points of faces
 * that then meet where they did not are moved half as far, up to six times,
 * and what still meets goes back to where it was (tt_selfint_delta covers
 * every state between the two positions). */
#include "selfint.h"
#include "tubetree/mesher.h"

#include <string.h>

static void place(tt_mesh *m, const double *from, const double *to, const double *scale)
{
    for (size_t i = 0; i < m->point_count; ++i)
        for (size_t a = 0; a < 3; ++a)
            m->points[3 * i + a] =
                from[3 * i + a] + scale[i] * (to[3 * i + a] - from[3 * i + a]);
}

tt_status tt_mesh_move_guarded(tt_context *ctx, tt_mesh *mesh, const double *to,
                               size_t *restored, size_t *held)
{
    if (restored)
        *restored = 0;
    if (held)
        *held = 0;
    if (!mesh || !to)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_move_guarded: needs a mesh and targets");
    const size_t np = mesh->point_count, nf = mesh->face_count, max_pairs = 4096;
    if (np == 0 || nf == 0)
        return TT_OK;
    double *from = tt_alloc(ctx, 3 * np * sizeof *from), *scale = tt_alloc(ctx, np * sizeof *scale);
    uint8_t *dirty = tt_alloc(ctx, nf);
    uint32_t *pairs = tt_alloc(ctx, 2 * max_pairs * sizeof *pairs);
    tt_selfint_delta *index = NULL;
    tt_status st = TT_OK;
    if (!from || !scale || !dirty || !pairs) {
        st = tt_error(ctx, TT_ERR_NOMEM, "surface: out of memory to move %zu points", np);
        goto done;
    }
    memcpy(from, mesh->points, 3 * np * sizeof *from);
    for (size_t i = 0; i < np; ++i)
        scale[i] = 1.0;
    place(mesh, from, to, scale);
    st = tt_selfint_delta_create(ctx, mesh, from, &index);
    for (int round = 0; st == TT_OK && round <= 6; ++round) {
        size_t count = 0;
        st = tt_selfint_delta_new_pairs(ctx, index, mesh, NULL, &count, pairs, max_pairs);
        if (st || count == 0)
            break;
        memset(dirty, 0, nf);
        for (size_t k = 0; k < 2 * (count < max_pairs ? count : max_pairs); ++k)
            dirty[pairs[k]] = 1;
        for (size_t f = 0; f < nf; ++f)
            if (dirty[f] || count > max_pairs)
                for (unsigned k = 0; k < mesh->face_size; ++k) {
                    uint32_t v = mesh->faces[(size_t)mesh->face_size * f + k];
                    scale[v] = round == 6 ? 0.0 : 0.5 * scale[v];
                }
        place(mesh, from, to, scale);
        if (round == 6 && restored)
            *restored = count;
    }
    if (st != TT_OK)
        memcpy(mesh->points, from, 3 * np * sizeof *from);
    else if (held)
        for (size_t i = 0; i < np; ++i)
            *held += scale[i] < 1.0;
done:
    tt_selfint_delta_destroy(index);
    tt_free(ctx, pairs);
    tt_free(ctx, dirty);
    tt_free(ctx, scale);
    tt_free(ctx, from);
    return st;
}
