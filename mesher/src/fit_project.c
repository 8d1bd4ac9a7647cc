/* The fit's projections: the root along a vertex normal (the ray), the
 * relaxation rounds (projection, smoothing between) and the end-of-fit fold
 * repair.  The design: fit.c. */
#include "fit_internal.h"

#include <math.h>
#include <string.h>

/* ---- the move along the normal ---------------------------------------- */

/* The distance function along one vertex's normal: the gathered cones when
 * they fit in the buffer, else the whole index. */
typedef struct {
    const tt_ideal *ideal;
    const uint32_t *ids;
    size_t nid;
    int all;
    const double *p, *n;
} ray;

static double ray_eval(const ray *r, double t)
{
    double q[3] = {r->p[0] + t * r->n[0], r->p[1] + t * r->n[1], r->p[2] + t * r->n[2]};
    return r->all ? tt_ideal_distance(r->ideal, q, NULL)
                  : tt_ideal_distance_among(r->ideal, r->ids, r->nid, q, NULL);
}

/* The first root of f(t) = d(p + t n) from t = 0 towards the surface
 * (t < 0 when d0 > 0), |t| <= limit, to |f| <= tol; at most `evals`
 * evaluations.  *found = 0 (and 0 returned) when the surface is not within
 * the limit. */
static double first_root(const ray *r, double d0, double limit, double tol, int evals, int *found)
{
    double dir = d0 > 0 ? -1.0 : 1.0;
    double ta = 0.0, fa = d0, tp = 0.0, fp = d0;
    *found = 0;
    int k = 0;
    for (; k < evals; k++) {
        if (fabs(fa) <= tol) {
            *found = 1;
            return ta;
        }
        double step = fabs(fa); /* sphere tracing: never past the surface */
        if (k > 0 && fp != fa) {
            double sec = fabs(fa * (ta - tp) / (fp - fa)); /* linear extrapolation to 0 */
            if (sec > step)
                step = fmin(1.1 * sec, 4.0 * step);
        }
        double tb = ta + dir * step;
        int at_limit = fabs(tb) >= limit;
        if (at_limit)
            tb = dir * limit;
        double fb = ray_eval(r, tb);
        if (fb == 0.0) {
            *found = 1;
            return tb;
        }
        if ((fb > 0) != (fa > 0)) { /* bracketed: Illinois regula falsi */
            int side = 0;
            for (k++; k < evals; k++) {
                double t = (ta * fb - tb * fa) / (fb - fa);
                double f = ray_eval(r, t);
                if (fabs(f) <= tol || f == 0.0) {
                    *found = 1;
                    return t;
                }
                if ((f > 0) == (fa > 0)) {
                    ta = t, fa = f;
                    if (side == -1)
                        fb *= 0.5;
                    side = -1;
                } else {
                    tb = t, fb = f;
                    if (side == 1)
                        fa *= 0.5;
                    side = 1;
                }
            }
            *found = 1; /* the bracket is small; its nearer end */
            return fabs(fa) < fabs(fb) ? ta : tb;
        }
        if (at_limit)
            return 0.0;
        tp = ta, fp = fa;
        ta = tb, fa = fb;
    }
    /* out of evaluations on the near side: the progress made never passes
     * the surface, keep it */
    *found = fabs(fa) < fabs(d0);
    return *found ? ta : 0.0;
}

/* ---- the relaxation: projection rounds with tangential smoothing between -- */

void fit_relax_free(tt_context *ctx, fit_relax *rx)
{
    tt_free(ctx, rx->start);
    tt_free(ctx, rx->ids);
    tt_free(ctx, rx->full);
    tt_free(ctx, rx->active);
    tt_free(ctx, rx->boundary);
    tt_free(ctx, rx->limit);
    tt_free(ctx, rx->weight);
    tt_free(ctx, rx->nb_start);
    tt_free(ctx, rx->nb);
}

/* Edge neighbours of every vertex (deduplicated) and boundary vertices (on
 * an edge of one face). */
tt_status fit_neighbours(tt_context *ctx, const tt_mesh *m, fit_relax *rx)
{
    size_t nv = m->point_count, nf = m->face_count, fs = m->face_size;
    rx->nb_start = tt_calloc(ctx, nv + 1, sizeof *rx->nb_start);
    rx->nb = tt_calloc(ctx, 2 * fs * nf + 1, sizeof *rx->nb);
    rx->boundary = tt_calloc(ctx, nv + 1, 1);
    if (!rx->nb_start || !rx->nb || !rx->boundary)
        return tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for the neighbours of %zu points", nv);
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            rx->nb_start[m->faces[fs * f + k] + 1]++;
            rx->nb_start[m->faces[fs * f + (k + 1) % fs] + 1]++;
        }
    for (size_t v = 0; v < nv; v++)
        rx->nb_start[v + 1] += rx->nb_start[v];
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            uint32_t a = m->faces[fs * f + k], b = m->faces[fs * f + (k + 1) % fs];
            rx->nb[rx->nb_start[a]++] = b;
            rx->nb[rx->nb_start[b]++] = a;
        }
    for (size_t v = nv; v > 0; v--)
        rx->nb_start[v] = rx->nb_start[v - 1];
    rx->nb_start[0] = 0;
    /* dedupe in place: an interior edge is listed twice (once per face), a
     * boundary edge once */
    size_t out = 0;
    for (size_t v = 0; v < nv; v++) {
        size_t b = rx->nb_start[v], e = rx->nb_start[v + 1], first = out;
        rx->nb_start[v] = first;
        for (size_t i = b; i < e; i++) {
            uint32_t w = rx->nb[i];
            int seen = 0, times = 0;
            for (size_t j = first; j < out; j++)
                seen |= rx->nb[j] == w;
            for (size_t j = b; j < e; j++)
                times += rx->nb[j] == w;
            if (times == 1)
                rx->boundary[v] = 1;
            if (!seen)
                rx->nb[out++] = w;
        }
    }
    rx->nb_start[nv] = out;
    return TT_OK;
}

double fit_eval_at(const tt_ideal *ideal, const fit_relax *rx, size_t v, const double q[3])
{
    return rx->full[v] ? tt_ideal_distance(ideal, q, NULL)
                       : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                 rx->start[v + 1] - rx->start[v], q, NULL);
}

double fit_eval_at_info(const tt_ideal *ideal, const fit_relax *rx, size_t v, const double q[3],
                        tt_ideal_info *info)
{
    return rx->full[v] ? tt_ideal_distance(ideal, q, info)
                       : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                 rx->start[v + 1] - rx->start[v], q, info);
}

/* One projection round: every projecting vertex — tube parts (round 0
 * only) along their current normal to the first crossing, joint regions
 * (relaxing and spanning) to the closest point — if that stays within its
 * limit of p0.  Counts the vertices that found no surface in unreached[0]
 * (joint regions) and unreached[1] (tube parts). */
void fit_project(const tt_ideal *ideal, const fit_relax *rx, tt_mesh *m, const double *p0,
                 const tt_fit_options *opt, int round, size_t unreached[2])
{
    unreached[0] = unreached[1] = 0;
    for (size_t v = 0; v < m->point_count; v++) {
        uint8_t a = rx->active[v];
        if (a != 1 && a != 2 && !(a == 3 && round == 0))
            continue;
        double *p = &m->points[3 * v];
        const double *o = &p0[3 * v];
        double lim = rx->limit[v], tol = 1e-6 * lim, q[3];
        int found = 0;
        if (a == 3) {
            const float *nf = &m->normals[3 * v];
            double n[3] = {nf[0], nf[1], nf[2]};
            if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0)
                continue;
            double d = fit_eval_at(ideal, rx, v, p);
            if (fabs(d) <= tol)
                continue;
            /* every query point stays within lim of p0, where the gathered
             * cones are exact */
            double e = sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                            (p[2] - o[2]) * (p[2] - o[2]));
            ray R = {ideal, rx->ids + rx->start[v], rx->start[v + 1] - rx->start[v], rx->full[v], p, n};
            double t = e < lim ? first_root(&R, d, lim - e, tol, opt->iterations, &found) : 0.0;
            for (int k = 0; k < 3; k++)
                q[k] = p[k] + t * n[k];
        } else {
            /* p is within lim of p0, so its nearest cone is gathered */
            tt_ideal_info info;
            double d = rx->full[v] ? tt_ideal_distance(ideal, p, &info)
                                   : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                             rx->start[v + 1] - rx->start[v], p, &info);
            if (fabs(d) <= tol)
                continue;
            found = isfinite(d);
            memcpy(q, info.closest, sizeof q);
        }
        double e2 = (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
                    (q[2] - o[2]) * (q[2] - o[2]);
        if (!found || e2 > lim * lim)
            unreached[a == 3]++;
        else
            memcpy(p, q, sizeof q);
    }
}

/* One round of tangential Laplacian smoothing (Jacobi, half way to the
 * neighbours' centroid, the normal component removed; spanning vertices
 * FIT_SPAN_PULL of the way, in full) of the active interior vertices, each
 * kept within its limit of p0; tmp: 3 x points. */
void fit_smooth(const fit_relax *rx, tt_mesh *m, const double *p0, double *tmp)
{
    size_t nv = m->point_count;
    memcpy(tmp, m->points, 3 * nv * sizeof *tmp);
    for (size_t v = 0; v < nv; v++) {
        size_t b = rx->nb_start[v], e = rx->nb_start[v + 1];
        if ((rx->active[v] != 1 && rx->active[v] != 2) || rx->boundary[v] || e == b)
            continue;
        double c[3] = {0, 0, 0};
        for (size_t i = b; i < e; i++)
            for (int k = 0; k < 3; k++)
                c[k] += tmp[3 * (size_t)rx->nb[i] + (size_t)k];
        const double *p = &tmp[3 * v];
        const float *n = &m->normals[3 * v];
        double D[3];
        for (int k = 0; k < 3; k++)
            D[k] = c[k] / (double)(e - b) - p[k];
        /* a vertex that folded in an earlier round (active 2) is smoothed in
         * full: it spans the fold between its projected neighbours */
        double dn = rx->active[v] == 2 ? 0.0 : D[0] * n[0] + D[1] * n[1] + D[2] * n[2];
        double q[3], e2 = 0;
        for (int k = 0; k < 3; k++) {
            q[k] = p[k] + (rx->active[v] == 2 ? FIT_SPAN_PULL : 0.5) * (D[k] - dn * n[k]);
            e2 += (q[k] - p0[3 * v + (size_t)k]) * (q[k] - p0[3 * v + (size_t)k]);
        }
        if (e2 <= rx->limit[v] * rx->limit[v])
            memcpy(&m->points[3 * v], q, sizeof q);
    }
}

/* Faces with a relaxing or spanning vertex into jf; returns their count. */
size_t fit_joint_faces(const fit_moves *mv, const fit_relax *rx, uint32_t *jf)
{
    const tt_mesh *m = mv->m;
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint8_t a = rx->active[m->faces[(size_t)m->face_size * f + k]];
            if (a == 1 || a == 2) {
                jf[n++] = (uint32_t)f;
                break;
            }
        }
    return n;
}

/* Area-weighted unit normals of the relaxing and spanning vertices, from
 * the joint faces jf (every face around such a vertex is one of them). */
void fit_local_normals(fit_moves *mv, const fit_relax *rx, const uint32_t *jf, size_t njf)
{
    tt_mesh *m = mv->m;
    unsigned fs = m->face_size;
    for (size_t j = 0; j < njf; j++)
        for (unsigned k = 0; k < fs; k++) {
            uint32_t v = m->faces[(size_t)fs * jf[j] + k];
            if (rx->active[v] == 1 || rx->active[v] == 2)
                m->normals[3 * (size_t)v] = m->normals[3 * (size_t)v + 1] = m->normals[3 * (size_t)v + 2] = 0;
        }
    for (size_t j = 0; j < njf; j++) {
        const uint32_t *q = &m->faces[(size_t)fs * jf[j]];
        double n[3] = {0, 0, 0};
        for (unsigned k = 0; k < fs; k++) {
            double c[3];
            fit_corner(m->points, q, fs, k, c);
            n[0] += c[0], n[1] += c[1], n[2] += c[2];
        }
        for (unsigned k = 0; k < fs; k++)
            if (rx->active[q[k]] == 1 || rx->active[q[k]] == 2)
                for (int i = 0; i < 3; i++)
                    m->normals[3 * (size_t)q[k] + (size_t)i] += (float)n[i];
    }
    for (size_t j = 0; j < njf; j++)
        for (unsigned k = 0; k < fs; k++) {
            uint32_t v = m->faces[(size_t)fs * jf[j] + k];
            if (rx->active[v] != 1 && rx->active[v] != 2)
                continue;
            float *n = &m->normals[3 * (size_t)v];
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            if (len > 0 && fabs(len - 1.0) > 1e-6)
                for (int i = 0; i < 3; i++)
                    n[i] = (float)(n[i] / len);
        }
}

/* New intersecting face pairs among the faces of joint regions (a relaxing
 * or spanning vertex) after a round: their vertices stop projecting and
 * span.  *fresh = vertices newly spanning. */
tt_status fit_span_new_pairs(tt_context *ctx, fit_moves *mv, fit_relax *rx, size_t *fresh)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, cap = 4096, count = 0;
    *fresh = 0;
    uint8_t *dirty = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_selfint_delta *idx = NULL;
    tt_status st = TT_OK;
    if (!dirty || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for the guard of %zu faces", nf);
    size_t any = 0;
    for (size_t f = 0; !st && f < nf; f++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint8_t a = rx->active[m->faces[(size_t)m->face_size * f + k]];
            if (a == 1 || a == 2)
                dirty[f] = 1;
        }
    for (size_t f = 0; !st && f < nf; f++)
        any += dirty[f];
    if (!st && any)
        st = tt_selfint_delta_create(ctx, m, mv->p0, &idx);
    if (!st && any)
        st = tt_selfint_delta_new_pairs(ctx, idx, m, dirty, &count, pairs, cap);
    if (count > cap)
        count = cap;
    for (size_t i = 0; !st && i < 2 * count; i++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint32_t v = m->faces[(size_t)m->face_size * pairs[i] + k];
            if (rx->active[v] == 1 || rx->active[v] == 3)
                rx->active[v] = 2, (*fresh)++;
        }
    tt_selfint_delta_destroy(idx);
    tt_free(ctx, dirty);
    tt_free(ctx, pairs);
    return st;
}

/* ---- the end-of-fit fold repair: span and project again, not retreat ---- */

/* Faces that fold after the relaxation, before any move is halved: their
 * joint-region vertices (relaxing or spanning, not on a boundary) span —
 * FIT_REPAIR_PULL of the way to their neighbours' centroid, within their
 * limit of p0 — and then each goes onto the closest point of the ideal
 * surface again where that folds none of its faces.  Up to FIT_REPAIR_ROUNDS
 * rounds, each testing only the faces near the vertices that moved.  Where
 * the base mesh is distorted (a thin branch on a thick parent) the
 * relaxation ends with a few folded faces at the crotch; halving their moves
 * pulls the crotch back towards where subdivision put it (up to a radius off
 * the surface), spanning them leaves it on the fillet between its projected
 * neighbours.  dirty: face_count bytes, the faces to test first (consumed); set
 * (vertices spanning, points_count bytes) and list (points_count indices)
 * scratch.  Returns the vertices that span. */
size_t fit_repair_folds(const tt_ideal *ideal, fit_moves *mv, const fit_relax *rx, uint8_t *dirty,
                        uint8_t *set, uint32_t *list, double *tmp)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, n = 0;
    memset(set, 0, m->point_count);
    for (int round = 0; round < FIT_REPAIR_ROUNDS; round++) {
        size_t fresh = 0;
        for (size_t f = 0; f < nf; f++) {
            if (!dirty[f])
                continue;
            dirty[f] = 0;
            if (!fit_folded(mv, f))
                continue;
            const uint32_t *q = &m->faces[(size_t)m->face_size * f];
            for (unsigned k = 0; k < m->face_size; k++) {
                uint32_t v = q[k];
                if ((rx->active[v] == 1 || rx->active[v] == 2) && !rx->boundary[v] && !set[v] &&
                    rx->nb_start[v + 1] > rx->nb_start[v])
                    set[v] = 1, list[n++] = v, fresh++;
            }
        }
        if (!fresh)
            break;
        for (size_t j = 0; j < n; j++) { /* span (Jacobi over the set) */
            size_t v = list[j], b = rx->nb_start[v], e = rx->nb_start[v + 1];
            double c[3] = {0, 0, 0}, e2 = 0;
            for (size_t i = b; i < e; i++)
                for (int k = 0; k < 3; k++)
                    c[k] += m->points[3 * (size_t)rx->nb[i] + (size_t)k];
            for (int k = 0; k < 3; k++) {
                double p = m->points[3 * v + (size_t)k];
                tmp[3 * j + (size_t)k] = p + FIT_REPAIR_PULL * (c[k] / (double)(e - b) - p);
                e2 += (tmp[3 * j + (size_t)k] - mv->p0[3 * v + (size_t)k]) * (tmp[3 * j + (size_t)k] - mv->p0[3 * v + (size_t)k]);
            }
            if (e2 > rx->limit[v] * rx->limit[v])
                memcpy(&tmp[3 * j], &m->points[3 * v], 3 * sizeof *tmp);
        }
        for (size_t j = 0; j < n; j++) {
            memcpy(&m->points[3 * list[j]], &tmp[3 * j], 3 * sizeof *tmp);
            fit_refresh_around(mv, list[j]);
        }
        for (size_t j = 0; j < n; j++) { /* onto the surface where that folds nothing */
            size_t v = list[j];
            double *p = &m->points[3 * v], keep[3], e2 = 0;
            tt_ideal_info info;
            double d = fit_eval_at_info(ideal, rx, v, p, &info);
            if (!isfinite(d))
                continue;
            for (int k = 0; k < 3; k++)
                e2 += (info.closest[k] - mv->p0[3 * v + (size_t)k]) * (info.closest[k] - mv->p0[3 * v + (size_t)k]);
            if (e2 > rx->limit[v] * rx->limit[v])
                continue;
            memcpy(keep, p, sizeof keep);
            double frac = 1.0;
            for (int t = 0; t < FIT_REPAIR_TRIES; t++, frac *= 0.5) {
                for (int k = 0; k < 3; k++)
                    p[k] = keep[k] + frac * (info.closest[k] - keep[k]);
                fit_refresh_around(mv, v);
                if (!fit_folds_around(mv, v))
                    break;
                memcpy(p, keep, sizeof keep);
                fit_refresh_around(mv, v);
            }
        }
        for (size_t j = 0; j < n; j++)
            fit_mark_near(mv, list[j], dirty);
    }
    return n;
}
