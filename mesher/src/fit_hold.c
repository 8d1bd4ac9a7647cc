/* The fit's per-vertex moves: fold tests, moves halved where they fold or
 * (the guard) make a new intersecting face pair, and held moves grown again
 * (regrow).  The design: fit.c. */
#include "fit_internal.h"

#include <math.h>
#include <string.h>

static void face_normal(const double *pts, const uint32_t *q, unsigned fs, double n[3]);

/* mv->fc of the faces around vertex v (after v moved). */
void fit_refresh_around(fit_moves *mv, size_t v)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        size_t f = mv->vf[i];
        face_normal(m->points, &m->faces[(size_t)m->face_size * f], m->face_size, &mv->fc[3 * f]);
    }
}

/* mv->fc of the faces list[0..n) (list NULL: all faces). */
void fit_refresh(fit_moves *mv, const uint32_t *list, size_t n)
{
    const tt_mesh *m = mv->m;
    if (!list)
        n = m->face_count;
    for (size_t j = 0; j < n; j++) {
        size_t f = list ? list[j] : j;
        face_normal(m->points, &m->faces[(size_t)m->face_size * f], m->face_size, &mv->fc[3 * f]);
    }
}

static int moving(const fit_moves *mv, size_t v)
{
    const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
    return mv->halved[v] < FIT_HALVINGS && (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]);
}

static void place(fit_moves *mv, size_t v)
{
    double *p = &mv->m->points[3 * v];
    const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
    double w = mv->halved[v] >= FIT_HALVINGS ? 0.0 : ldexp(1.0, -(int)mv->halved[v]);
    for (int k = 0; k < 3; k++)
        p[k] = w == 1.0 ? b[k] : a[k] + w * (b[k] - a[k]);
}

/* Halve the moves of face f's vertices; marks their faces in dirty.
 * Returns the number of vertices changed. */
static size_t hold_face(fit_moves *mv, size_t f, uint8_t *dirty)
{
    const tt_mesh *m = mv->m;
    size_t changed = 0;
    for (unsigned k = 0; k < m->face_size; k++) {
        uint32_t v = m->faces[(size_t)m->face_size * f + k];
        if (!moving(mv, v))
            continue;
        mv->halved[v]++;
        place(mv, v);
        fit_refresh_around(mv, v);
        changed++;
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 1;
    }
    return changed;
}

void fit_corner(const double *pts, const uint32_t *q, unsigned fs, unsigned k, double c[3])
{
    const double *a = &pts[3 * q[(k + fs - 1) % fs]], *b = &pts[3 * q[k]], *d = &pts[3 * q[(k + 1) % fs]];
    double e[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]}, g[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    c[0] = e[1] * g[2] - e[2] * g[1], c[1] = e[2] * g[0] - e[0] * g[2], c[2] = e[0] * g[1] - e[1] * g[0];
}

/* 2 x the vector area of face q (the sum of its corners). */
static void face_normal(const double *pts, const uint32_t *q, unsigned fs, double n[3])
{
    n[0] = n[1] = n[2] = 0;
    for (unsigned k = 0; k < fs; k++) {
        double c[3];
        fit_corner(pts, q, fs, k, c);
        n[0] += c[0], n[1] += c[1], n[2] += c[2];
    }
}

static int turned(const double a[3], const double b[3])
{
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return ab < FIT_FOLD_TURN * sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) *
                                     (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
}

/* Face f folded with the points pts (mv->p0, or the mesh's points with
 * mv->fc current): a corner turned against the face's normal, or the normal
 * turned by more than FIT_FOLD_TURN from a face sharing a vertex (or, after
 * moving, from its own before the fit). */
static int folded_at(const fit_moves *mv, const double *pts, size_t f)
{
    const tt_mesh *m = mv->m;
    unsigned fs = m->face_size;
    const uint32_t *q = &m->faces[(size_t)fs * f];
    const double *nrm = pts == mv->p0 ? mv->fn : mv->fc, *N = &nrm[3 * f];
    for (unsigned k = 0; k < fs; k++) {
        double a[3];
        fit_corner(pts, q, fs, k, a);
        if (a[0] * N[0] + a[1] * N[1] + a[2] * N[2] <= 0)
            return 1;
    }
    if (pts != mv->p0 && turned(N, &mv->fn[3 * f]))
        return 1;
    for (unsigned k = 0; k < fs; k++)
        for (size_t i = mv->vf_start[q[k]]; i < mv->vf_start[q[k] + 1]; i++) {
            size_t g = mv->vf[i];
            if (g != f && turned(N, &nrm[3 * g]))
                return 1;
        }
    return 0;
}

/* Face f folded by the move: folded now, and not before the fit. */
int fit_folded(const fit_moves *mv, size_t f)
{
    return !mv->fold0[f] && folded_at(mv, mv->m->points, f);
}

/* Folds among the faces marked in check (consumed), repaired by halving
 * until none is left; faces around every changed vertex are marked in
 * touched (may be NULL).  scratch: face_count bytes.  Returns repairs. */
size_t fit_unfold(fit_moves *mv, uint8_t *check, uint8_t *scratch, uint8_t *touched)
{
    size_t nf = mv->m->face_count, repairs = 0;
    for (;;) {
        size_t changed = 0;
        memset(scratch, 0, nf);
        for (size_t f = 0; f < nf; f++)
            if (check[f] && fit_folded(mv, f)) {
                changed += hold_face(mv, f, scratch);
                repairs++;
            }
        memcpy(check, scratch, nf);
        if (touched)
            for (size_t f = 0; f < nf; f++)
                touched[f] |= scratch[f];
        if (!changed)
            break;
    }
    return repairs;
}

tt_status fit_moves_init(tt_context *ctx, fit_moves *mv, tt_mesh *m)
{
    memset(mv, 0, sizeof *mv);
    mv->m = m;
    size_t nv = m->point_count, nf = m->face_count, fs = m->face_size;
    mv->p0 = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *mv->p0);
    mv->p1 = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *mv->p1);
    mv->halved = tt_calloc(ctx, nv ? nv : 1, 1);
    mv->vf_start = tt_calloc(ctx, nv + 1, sizeof *mv->vf_start);
    mv->vf = tt_calloc(ctx, fs * nf + 1, sizeof *mv->vf);
    mv->fn = tt_calloc(ctx, 3 * nf + 3, sizeof *mv->fn);
    mv->fc = tt_calloc(ctx, 3 * nf + 3, sizeof *mv->fc);
    mv->fold0 = tt_calloc(ctx, nf + 1, 1);
    if (!mv->p0 || !mv->p1 || !mv->halved || !mv->vf_start || !mv->vf || !mv->fn || !mv->fc ||
        !mv->fold0)
        return tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for %zu points", nv);
    memcpy(mv->p0, m->points, 3 * nv * sizeof *mv->p0);
    for (size_t i = 0; i < fs * nf; i++)
        mv->vf_start[m->faces[i] + 1]++;
    for (size_t v = 0; v < nv; v++)
        mv->vf_start[v + 1] += mv->vf_start[v];
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            uint32_t v = m->faces[fs * f + k];
            mv->vf[mv->vf_start[v]++] = (uint32_t)f;
        }
    for (size_t v = nv; v > 0; v--)
        mv->vf_start[v] = mv->vf_start[v - 1];
    mv->vf_start[0] = 0;
    for (size_t f = 0; f < nf; f++) { /* sum of the corners: 2 x vector area */
        double *N = &mv->fn[3 * f];
        for (unsigned k = 0; k < fs; k++) {
            double c[3];
            fit_corner(mv->p0, &m->faces[fs * f], (unsigned)fs, k, c);
            N[0] += c[0], N[1] += c[1], N[2] += c[2];
        }
    }
    for (size_t f = 0; f < nf; f++)
        mv->fold0[f] = (uint8_t)folded_at(mv, mv->p0, f);
    return TT_OK;
}

void fit_moves_free(tt_context *ctx, fit_moves *mv)
{
    tt_free(ctx, mv->p0);
    tt_free(ctx, mv->p1);
    tt_free(ctx, mv->halved);
    tt_free(ctx, mv->vf_start);
    tt_free(ctx, mv->vf);
    tt_free(ctx, mv->fn);
    tt_free(ctx, mv->fc);
    tt_free(ctx, mv->fold0);
}

/* Largest squared move of face f's vertices as they are placed now. */
static double face_move(const fit_moves *mv, size_t f)
{
    const tt_mesh *m = mv->m;
    double worst = 0.0;
    for (unsigned k = 0; k < m->face_size; k++) {
        size_t v = m->faces[(size_t)m->face_size * f + k];
        const double *p = &m->points[3 * v], *o = &mv->p0[3 * v];
        double e = (p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                   (p[2] - o[2]) * (p[2] - o[2]);
        if (e > worst)
            worst = e;
    }
    return worst;
}

/* 1 if a face around vertex v folds by the move (mv->fc current). */
int fit_folds_around(const fit_moves *mv, size_t v)
{
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
        if (fit_folded(mv, mv->vf[i]))
            return 1;
    return 0;
}

/* Marks in dirty the faces whose fold test can change when v moves: the
 * faces around v and the faces sharing a vertex with them. */
void fit_mark_near(const fit_moves *mv, size_t v, uint8_t *dirty)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        const uint32_t *q = &m->faces[(size_t)m->face_size * mv->vf[i]];
        for (unsigned k = 0; k < m->face_size; k++)
            for (size_t j = mv->vf_start[q[k]]; j < mv->vf_start[q[k] + 1]; j++)
                dirty[mv->vf[j]] = 1;
    }
}

/* 1 if a face whose fold test depends on where v is folds by the move: the
 * faces around the corners of v's faces (mv->fc current). */
static int folds_near(const fit_moves *mv, size_t v)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        const uint32_t *q = &m->faces[(size_t)m->face_size * mv->vf[i]];
        for (unsigned k = 0; k < m->face_size; k++)
            if (fit_folds_around(mv, q[k]))
                return 1;
    }
    return 0;
}

/* Vertex v's move doubled back (one halving undone) when that folds no face
 * and (idx not NULL) makes no new intersecting pair with the faces around
 * it; else it stays.  dirty: face_count zero bytes (left zero).  *ok = 1 if
 * it grew. */
static tt_status grow_one(tt_context *ctx, fit_moves *mv, const tt_selfint_delta *idx, size_t v,
                          uint8_t *dirty, int *ok)
{
    tt_status st = TT_OK;
    mv->halved[v]--;
    place(mv, v);
    fit_refresh_around(mv, v);
    int bad = folds_near(mv, v);
    if (!bad && idx) {
        size_t count = 0;
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 1;
        st = tt_selfint_delta_new_pairs(ctx, idx, mv->m, dirty, &count, NULL, 0);
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 0;
        bad = st || count > 0;
    }
    if (bad) {
        mv->halved[v]++;
        place(mv, v);
        fit_refresh_around(mv, v);
    }
    *ok = !bad;
    return st;
}

/* The growing vertices (up[v] = 1) at the corners of face f go back to
 * their held place and wait for their turn alone (up[v] = 2); returns how
 * many. */
static size_t ungrow_face(fit_moves *mv, size_t f, uint8_t *up)
{
    const tt_mesh *m = mv->m;
    const uint32_t *q = &m->faces[(size_t)m->face_size * f];
    size_t n = 0;
    for (unsigned k = 0; k < m->face_size; k++)
        if (up[q[k]] == 1) {
            up[q[k]] = 2;
            mv->halved[q[k]]++;
            place(mv, q[k]);
            fit_refresh_around(mv, q[k]);
            n++;
        }
    return n;
}

/* Moves held back (halved by unfold or the guard) grown again.  The halving
 * holds back all four corners of a face, and of a pair the face that moved
 * more, until the pair is gone: where two walls move towards each other (a
 * radius jump's ball beside a branch, fitted to the same target) both stay
 * far short of where they would meet.  Each pass doubles every held move
 * back at once; while a face folds or (idx not NULL) a new pair meets, the
 * growing vertices near it go back, and those then try alone (grow_one), in
 * turn: one test for the many that fit, one each for those that compete for
 * the same room.  Passes until one grows none, at most FIT_REGROW_PASSES.
 * *grown = moves doubled and kept. */
tt_status fit_regrow(tt_context *ctx, fit_moves *mv, const tt_selfint_delta *idx, size_t *grown)
{
    tt_mesh *m = mv->m;
    size_t nv = m->point_count, nf = m->face_count, cap = 4096;
    uint8_t *up = tt_calloc(ctx, nv + 1, 1), *near = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_status st = TT_OK;
    *grown = 0;
    if (!up || !near || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for regrowing the moves of %zu faces", nf);
    for (int pass = 0; !st && pass < FIT_REGROW_PASSES; pass++) {
        size_t n = 0;
        for (size_t v = 0; v < nv; v++) {
            const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
            if (mv->halved[v] && (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])) {
                mv->halved[v]--;
                place(mv, v);
                up[v] = 1;
                n++;
            }
        }
        for (size_t v = 0; v < nv; v++)
            if (up[v])
                fit_refresh_around(mv, v);
        while (!st && n) { /* all at once, until nothing folds or meets anew */
            memset(near, 0, nf);
            for (size_t v = 0; v < nv; v++)
                if (up[v] == 1)
                    fit_mark_near(mv, v, near);
            size_t back = 0;
            for (size_t f = 0; f < nf; f++)
                if (near[f] && fit_folded(mv, f))
                    for (size_t i = 0; i < m->face_size; i++) { /* the faces around its corners */
                        uint32_t c = m->faces[(size_t)m->face_size * f + i];
                        for (size_t j = mv->vf_start[c]; j < mv->vf_start[c + 1]; j++)
                            back += ungrow_face(mv, mv->vf[j], up);
                    }
            size_t count = 0;
            if (idx) {
                memset(near, 0, nf);
                for (size_t v = 0; v < nv; v++)
                    if (up[v] == 1)
                        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
                            near[mv->vf[i]] = 1;
                st = tt_selfint_delta_new_pairs(ctx, idx, m, near, &count, pairs, cap);
            }
            for (size_t i = 0; !st && i < (count < cap ? count : cap); i++)
                back += ungrow_face(mv, pairs[2 * i], up) + ungrow_face(mv, pairs[2 * i + 1], up);
            n -= back;
            if (!back)
                break;
        }
        memset(near, 0, nf);
        for (size_t v = 0; !st && v < nv; v++) /* those that went back, alone */
            if (up[v] == 2) {
                int ok = 0;
                st = grow_one(ctx, mv, idx, v, near, &ok);
                n += (size_t)ok;
            }
        memset(up, 0, nv);
        *grown += n;
        if (!n)
            break;
    }
    tt_free(ctx, up);
    tt_free(ctx, near);
    tt_free(ctx, pairs);
    return st;
}

/* The guard: new intersecting pairs (tt_selfint_delta) held back by halving
 * (then folds around them repaired) until none is left; only the faces
 * around changed vertices are tested again.  *left = new pairs that remain
 * when nothing more can be held back (does not happen: a pair whose
 * vertices are all back where subdivision put them is not new). */
tt_status fit_guard(tt_context *ctx, fit_moves *mv, size_t *repairs, size_t *left, size_t *grown)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, cap = 4096, count = 0;
    tt_selfint_delta *idx = NULL;
    uint8_t *dirty = tt_calloc(ctx, nf + 1, 1), *check = tt_calloc(ctx, nf + 1, 1),
            *scratch = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_status st = TT_OK;
    *grown = 0;
    if (!dirty || !check || !scratch || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for the guard of %zu faces", nf);
    if (!st) /* the boxes swept from p0 to p1 hold every halved state */
        st = tt_selfint_delta_create(ctx, &(tt_mesh){.points = mv->p1, .point_count = m->point_count,
                                                     .faces = m->faces, .face_count = nf,
                                                     .face_size = m->face_size},
                                     mv->p0, &idx);
    *repairs = *left = 0;
    /* first round: every face that moved */
    for (size_t f = 0; !st && f < nf; f++)
        for (unsigned k = 0; k < m->face_size; k++)
            if (moving(mv, m->faces[(size_t)m->face_size * f + k]))
                dirty[f] = 1;
    while (!st) {
        st = tt_selfint_delta_new_pairs(ctx, idx, m, dirty, &count, pairs, cap);
        if (st || count == 0)
            break;
        if (count > cap)
            count = cap; /* repair these; the others show up again */
        memset(dirty, 0, nf);
        size_t changed = 0;
        for (size_t i = 0; i < count; i++) {
            /* the face that moved more first; the other when it cannot */
            uint32_t a = pairs[2 * i], b = pairs[2 * i + 1];
            if (face_move(mv, b) > face_move(mv, a))
                a = b, b = pairs[2 * i];
            size_t c = hold_face(mv, a, dirty);
            changed += c ? c : hold_face(mv, b, dirty);
        }
        *repairs += count;
        if (!changed) {
            *left = count;
            break;
        }
        memcpy(check, dirty, nf);
        *repairs += fit_unfold(mv, check, scratch, dirty);
    }
    if (!st)
        st = fit_regrow(ctx, mv, idx, grown);
    tt_free(ctx, dirty);
    tt_free(ctx, check);
    tt_free(ctx, scratch);
    tt_free(ctx, pairs);
    tt_selfint_delta_destroy(idx);
    return st;
}
