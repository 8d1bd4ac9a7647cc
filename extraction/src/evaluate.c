/* Comparing an extracted tree with a reference (extraction.h): the
 * Rotterdam coronary evaluation framework (Schaap et al., MedIA 2009) on
 * whole trees, plus branch detection counts and radius errors.
 *
 * Both trees are resampled every step_mm along their slabs.  A reference
 * point is TPR when the nearest extracted point lies within its radius, else
 * FN; an extracted point is TPM when the nearest reference point lies within
 * that point's radius, else FP.  OV = (TPM + TPR) / all points; OF = share of
 * reference points reached from the root without a miss; OT = OV over
 * reference radius >= ot_min_radius_mm; AI = mean distance of matched points. */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

void tt_compare_options_default(tt_compare_options *o)
{
    o->step_mm = 0.1;
    o->ot_min_radius_mm = 0.75;
    o->branch_found = 0.5;
    o->branch_min_radius_mm = 0.0;
}

typedef struct samples_ {
    size_t n, cap;
    double (*p)[3];
    double *r;
    int32_t *seg;
    /* spatial hash: points sorted by cell */
    double cell, lo[3];
    size_t dims[3];
    size_t *start; /* [cells + 1] */
    size_t *idx;
} samples_;

static void samples_free(tt_context *ctx, samples_ *s)
{
    tt_free(ctx, s->p);
    tt_free(ctx, s->r);
    tt_free(ctx, s->seg);
    tt_free(ctx, s->start);
    tt_free(ctx, s->idx);
    memset(s, 0, sizeof *s);
}

static int push(tt_context *ctx, samples_ *s, const double p[3], double r, int32_t seg)
{
    if (s->n == s->cap) {
        size_t c = s->cap ? 2 * s->cap : 1024;
        double (*p2)[3] = tt_realloc(ctx, s->p, c * sizeof *p2);
        if (p2) s->p = p2;
        double *r2 = tt_realloc(ctx, s->r, c * sizeof *r2);
        if (r2) s->r = r2;
        int32_t *g2 = tt_realloc(ctx, s->seg, c * sizeof *g2);
        if (g2) s->seg = g2;
        if (!p2 || !r2 || !g2)
            return 0;
        s->cap = c;
    }
    memcpy(s->p[s->n], p, sizeof s->p[0]);
    s->r[s->n] = r;
    s->seg[s->n] = seg;
    s->n++;
    return 1;
}

/* Samples of segment i: from its joint (excluded for child segments, which
 * the parent's last sample covers) to its end, every step. */
static int resample(tt_context *ctx, const tt_tree *t, double step, samples_ *s)
{
    const tt_segment *seg = tt_tree_segments(t);
    const tt_section *sec = tt_tree_sections(t);
    for (size_t i = 0; i < tt_tree_segment_count(t); ++i) {
        const tt_section *a = sec + seg[i].first;
        double carry = seg[i].parent >= 0 ? step : 0.0; /* distance to the next sample */
        for (uint32_t k = 0; k + 1 < seg[i].count; ++k) {
            const tt_section *p = a + k, *q = a + k + 1;
            double d[3] = {q->c[0] - p->c[0], q->c[1] - p->c[1], q->c[2] - p->c[2]};
            double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            double u = carry;
            while (u <= len) {
                double f = len > 0 ? u / len : 0.0;
                double x[3] = {p->c[0] + f * d[0], p->c[1] + f * d[1], p->c[2] + f * d[2]};
                if (!push(ctx, s, x, p->r + f * (q->r - p->r), (int32_t)i))
                    return 0;
                u += step;
            }
            carry = u - len;
        }
    }
    return 1;
}

static size_t cell_of(const samples_ *s, const double p[3], long c[3])
{
    for (int a = 0; a < 3; ++a) {
        c[a] = (long)floor((p[a] - s->lo[a]) / s->cell);
    }
    return 0;
}

static int build_hash(tt_context *ctx, samples_ *s, double cell)
{
    s->cell = cell;
    double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int a = 0; a < 3; ++a)
        s->lo[a] = INFINITY;
    for (size_t i = 0; i < s->n; ++i)
        for (int a = 0; a < 3; ++a) {
            s->lo[a] = fmin(s->lo[a], s->p[i][a]);
            hi[a] = fmax(hi[a], s->p[i][a]);
        }
    size_t cells = 1;
    for (int a = 0; a < 3; ++a) {
        s->dims[a] = s->n ? (size_t)floor((hi[a] - s->lo[a]) / cell) + 1 : 1;
        cells *= s->dims[a];
    }
    s->start = tt_calloc(ctx, cells + 1, sizeof *s->start);
    s->idx = tt_alloc(ctx, (s->n ? s->n : 1) * sizeof *s->idx);
    size_t *key = tt_alloc(ctx, (s->n ? s->n : 1) * sizeof *key);
    if (!s->start || !s->idx || !key) {
        tt_free(ctx, key);
        return 0;
    }
    for (size_t i = 0; i < s->n; ++i) {
        long c[3];
        cell_of(s, s->p[i], c);
        key[i] = (size_t)c[0] + s->dims[0] * ((size_t)c[1] + s->dims[1] * (size_t)c[2]);
        s->start[key[i] + 1]++;
    }
    for (size_t c = 0; c < cells; ++c)
        s->start[c + 1] += s->start[c];
    size_t *fill = tt_calloc(ctx, cells, sizeof *fill);
    if (!fill) {
        tt_free(ctx, key);
        return 0;
    }
    for (size_t i = 0; i < s->n; ++i)
        s->idx[s->start[key[i]] + fill[key[i]]++] = i;
    tt_free(ctx, fill);
    tt_free(ctx, key);
    return 1;
}

/* Nearest sample of s to p within max_d (SIZE_MAX if none). */
static size_t nearest(const samples_ *s, const double p[3], double max_d, double *dist)
{
    long c[3];
    cell_of(s, p, c);
    double best = max_d * max_d;
    size_t bi = SIZE_MAX;
    long rmax = (long)ceil(max_d / s->cell) + 1;
    for (long ring = 0; ring <= rmax; ++ring) {
        if (bi != SIZE_MAX && (double)(ring - 1) * s->cell > sqrt(best))
            break;
        for (long z = c[2] - ring; z <= c[2] + ring; ++z)
            for (long y = c[1] - ring; y <= c[1] + ring; ++y)
                for (long x = c[0] - ring; x <= c[0] + ring; ++x) {
                    if (labs(x - c[0]) != ring && labs(y - c[1]) != ring && labs(z - c[2]) != ring)
                        continue;
                    if (x < 0 || y < 0 || z < 0 || x >= (long)s->dims[0] || y >= (long)s->dims[1] ||
                        z >= (long)s->dims[2])
                        continue;
                    size_t k = (size_t)x + s->dims[0] * ((size_t)y + s->dims[1] * (size_t)z);
                    for (size_t m = s->start[k]; m < s->start[k + 1]; ++m) {
                        size_t i = s->idx[m];
                        double d[3] = {s->p[i][0] - p[0], s->p[i][1] - p[1], s->p[i][2] - p[2]};
                        double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        if (dd < best) {
                            best = dd;
                            bi = i;
                        }
                    }
                }
    }
    *dist = sqrt(best);
    return bi;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

tt_status tt_tree_compare(tt_context *ctx, const tt_tree *ext, const tt_tree *ref,
                          const tt_compare_options *opt, tt_compare_result *res)
{
    tt_compare_options o;
    if (opt)
        o = *opt;
    else
        tt_compare_options_default(&o);
    if (!ext || !ref || !res || !(o.step_mm > 0))
        return tt_error(ctx, TT_ERR_USAGE, "tt_tree_compare needs two trees, a "
                        "result and step_mm > 0");
    memset(res, 0, sizeof *res);
    samples_ E, R;
    memset(&E, 0, sizeof E);
    memset(&R, 0, sizeof R);
    tt_status st = TT_OK;
    uint8_t *ref_ok = NULL, *seg_ok = NULL;
    size_t *ext_near = NULL;
    double *rel = NULL;
    size_t nseg_r = tt_tree_segment_count(ref), nseg_e = tt_tree_segment_count(ext);
    double *seg_stats = NULL; /* per ext segment: points, tpm, length, max dist from joint */
    if (!resample(ctx, ext, o.step_mm, &E) || !resample(ctx, ref, o.step_mm, &R)) {
        st = tt_error(ctx, TT_ERR_NOMEM, "tree comparison: out of memory resampling the trees");
        goto done;
    }
    double rmax = 0;
    for (size_t i = 0; i < R.n; ++i)
        rmax = fmax(rmax, R.r[i]);
    double cell = fmax(4.0 * o.step_mm, 1.0);
    if (!build_hash(ctx, &E, cell) || !build_hash(ctx, &R, cell)) {
        st = tt_error(ctx, TT_ERR_NOMEM, "tree comparison: out of memory for the point hash");
        goto done;
    }
    ref_ok = tt_calloc(ctx, R.n ? R.n : 1, 1);
    ext_near = tt_alloc(ctx, (R.n ? R.n : 1) * sizeof *ext_near);
    rel = tt_alloc(ctx, (R.n ? R.n : 1) * sizeof *rel);
    seg_ok = tt_calloc(ctx, nseg_r ? nseg_r : 1, 1);
    seg_stats = tt_calloc(ctx, (nseg_e ? nseg_e : 1) * 4, sizeof *seg_stats);
    if (!ref_ok || !ext_near || !rel || !seg_ok || !seg_stats) {
        st = tt_error(ctx, TT_ERR_NOMEM, "tree comparison: out of memory");
        goto done;
    }
    double dsum = 0, dsum_e = 0;
    size_t ot_all = 0, ot_ok = 0, nrel = 0;
    double rel_sum = 0;
    res->ref_points = R.n;
    res->ext_points = E.n;
    for (size_t i = 0; i < R.n; ++i) {
        double d;
        size_t j = E.n ? nearest(&E, R.p[i], R.r[i], &d) : SIZE_MAX;
        ext_near[i] = j;
        int big = R.r[i] >= o.ot_min_radius_mm;
        ot_all += big;
        if (j != SIZE_MAX && d < R.r[i]) {
            ref_ok[i] = 1;
            res->tpr++;
            ot_ok += big;
            dsum += d;
            double e = (E.r[j] - R.r[i]) / R.r[i];
            rel[nrel++] = fabs(e);
            rel_sum += e;
        } else {
            res->fn++;
        }
    }
    for (size_t i = 0; i < E.n; ++i) {
        double d;
        size_t j = R.n ? nearest(&R, E.p[i], rmax, &d) : SIZE_MAX;
        int32_t s = E.seg[i];
        seg_stats[4 * s + 0] += 1;
        if (j != SIZE_MAX && d < R.r[j]) {
            res->tpm++;
            dsum += d;
            dsum_e += d;
            seg_stats[4 * s + 1] += 1;
            if (R.r[j] >= o.ot_min_radius_mm) {
                ot_ok++;
                ot_all++;
            }
        } else {
            res->fp++;
            if (j != SIZE_MAX && R.r[j] >= o.ot_min_radius_mm)
                ot_all++;
        }
    }
    size_t all = R.n + E.n;
    res->ov = all ? (double)(res->tpm + res->tpr) / (double)all : 0.0;
    res->ot = ot_all ? (double)ot_ok / (double)ot_all : 0.0;
    res->ai_mm = (res->tpm + res->tpr) ? dsum / (double)(res->tpm + res->tpr) : 0.0;
    res->mean_distance_mm = res->tpm ? dsum_e / (double)res->tpm : 0.0;
    if (nrel) {
        qsort(rel, nrel, sizeof *rel, cmp_double);
        res->radius_error_median = nrel % 2 ? rel[nrel / 2] : 0.5 * (rel[nrel / 2 - 1] + rel[nrel / 2]);
        res->radius_error_mean = rel_sum / (double)nrel;
    }
    /* OF: reference points reached from the root without a miss.  Samples
     * are in segment order, parents first; a segment starts in its parent's
     * state at its end. */
    {
        size_t of = 0, k = 0;
        const tt_segment *rs = tt_tree_segments(ref);
        for (size_t s = 0; s < nseg_r; ++s) {
            int ok = rs[s].parent < 0 ? 1 : seg_ok[rs[s].parent];
            for (; k < R.n && R.seg[k] == (int32_t)s; ++k) {
                ok = ok && ref_ok[k];
                of += ok;
            }
            seg_ok[s] = (uint8_t)ok;
        }
        res->of = R.n ? (double)of / (double)R.n : 0.0;
    }
    /* reference branches found */
    {
        size_t k = 0;
        for (size_t s = 0; s < nseg_r; ++s) {
            size_t cnt = 0, ok = 0;
            double rs = 0;
            for (; k < R.n && R.seg[k] == (int32_t)s; ++k) {
                cnt++;
                ok += ref_ok[k];
                rs += R.r[k];
            }
            if (!cnt || rs / (double)cnt < o.branch_min_radius_mm)
                continue;
            res->ref_branches++;
            if ((double)ok >= o.branch_found * (double)cnt)
                res->ref_branches_found++;
        }
    }
    /* spurious extracted branches: mostly unmatched, or a leaf that never
     * leaves the reference vessel around its joint (a spur inside the lumen) */
    {
        const tt_segment *es = tt_tree_segments(ext);
        const tt_section *ec = tt_tree_sections(ext);
        for (size_t s = 0; s < nseg_e; ++s) {
            res->ext_branches++;
            double pts = seg_stats[4 * s], tpm = seg_stats[4 * s + 1];
            int spurious = pts > 0 && tpm < 0.5 * pts;
            if (!spurious && es[s].parent >= 0 && es[s].first_child < 0) {
                const tt_section *j = ec + es[s].first;
                double d, reach = 0;
                size_t q = R.n ? nearest(&R, j->c, rmax + 1.0, &d) : SIZE_MAX;
                double rj = q != SIZE_MAX ? R.r[q] : 0.0;
                for (uint32_t m = 1; m < es[s].count; ++m) {
                    const tt_section *p = ec + es[s].first + m;
                    double dd[3] = {p->c[0] - j->c[0], p->c[1] - j->c[1], p->c[2] - j->c[2]};
                    reach = fmax(reach, sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]));
                }
                if (q != SIZE_MAX && reach < rj)
                    spurious = 1;
            }
            res->ext_branches_spurious += spurious;
        }
    }
done:
    samples_free(ctx, &E);
    samples_free(ctx, &R);
    tt_free(ctx, ref_ok);
    tt_free(ctx, ext_near);
    tt_free(ctx, rel);
    tt_free(ctx, seg_ok);
    tt_free(ctx, seg_stats);
    return st;
}
