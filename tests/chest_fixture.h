/* Test fixture: the chest CTA's truth (../shared/data/chest-cta): the
 * aorta_report.json landmarks and diameters, the aortic path of a tree and
 * mask look-ups, shared by test_extract.c and bench_chest. */
#ifndef TT_CHEST_FIXTURE_H
#define TT_CHEST_FIXTURE_H

#include "tubetree/extraction.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline int in_mask(const tt_volume *m, const double p[3])
{
    double ijk[3];
    if (!tt_volume_lps_to_index(m, p, ijk))
        return 0;
    long i = lround(ijk[0]), j = lround(ijk[1]), k = lround(ijk[2]);
    if (i < 0 || j < 0 || k < 0 || i >= (long)m->dim[0] || j >= (long)m->dim[1] ||
        k >= (long)m->dim[2])
        return 0;
    return TT_VOXEL(m, i, j, k) > 0.5f;
}

/* Centerline length (mm) of the tree inside mask m. */
static inline double length_in(const tt_tree *t, const tt_volume *m)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    double len = 0;
    for (size_t s = 0; s < tt_tree_segment_count(t); ++s)
        for (uint32_t k = 1; k < sg[s].count; ++k) {
            const tt_section *a = sc + sg[s].first + k - 1, *b = a + 1;
            if (in_mask(m, b->c))
                len += sqrt((a->c[0] - b->c[0]) * (a->c[0] - b->c[0]) +
                            (a->c[1] - b->c[1]) * (a->c[1] - b->c[1]) +
                            (a->c[2] - b->c[2]) * (a->c[2] - b->c[2]));
        }
    return len;
}

/* Length (mm) of the segments path_seg[0..npath) of t; *inside: of it, the
 * slabs whose far end lies in mask m. */
static inline double path_length(const tt_tree *t, const size_t *path_seg, size_t npath,
                                 const tt_volume *m, double *inside)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    double len = 0;
    *inside = 0;
    for (size_t q = 0; q < npath; ++q)
        for (uint32_t k = 1; k < sg[path_seg[q]].count; ++k) {
            const tt_section *x = sc + sg[path_seg[q]].first + k - 1, *y = x + 1;
            double d = sqrt((x->c[0] - y->c[0]) * (x->c[0] - y->c[0]) +
                            (x->c[1] - y->c[1]) * (x->c[1] - y->c[1]) +
                            (x->c[2] - y->c[2]) * (x->c[2] - y->c[2]));
            len += d;
            if (in_mask(m, y->c))
                *inside += d;
        }
    return len;
}

/* aorta_report.json landmarks: the middle of each measured diameter
 * (RAS mm -> LPS: x and y negated here already), diameter and true-lumen
 * diameter (mm): the report's "diameter" spans the whole aorta (true and
 * false lumen, wall to wall), "diameter_tl" the true lumen alone (0 where
 * the report has none).  lm_pd: the perpendicular diameters, total and
 * true lumen. */
static const char *const lm_name[10] = {
    "annulus", "sinuses of Valsalva", "sinotubular junction", "mid ascending",
    "distal ascending", "mid arch", "proximal descending", "mid descending",
    "descending (T12)", "abdominal (celiac)"};
static const double lm[10][5] = {{13.8, -182.8, 661.1, 27, 27}, {7.8, -189.6, 671.3, 35, 35},
                          {4.9, -186.1, 681.0, 34, 32},  {4.9, -184.5, 698.6, 35, 33},
                          {5.8, -178.0, 717.6, 33, 32},  {15.3, -172.9, 733.9, 33, 24},
                          {18.6, -156.5, 745.9, 33, 28}, {30.1, -103.7, 665.8, 31, 0},
                          {-2.7, -136.9, 573.7, 31, 0},  {-1.0, -136.5, 565.3, 30, 3}};
static const double lm_pd[10][2] = {{23, 20}, {32, 32}, {32, 30}, {32, 30}, {31, 30},
                             {29, 22}, {29, 25}, {29, 30}, {30, 30}, {28, 28}};

/* The aortic centerline: the tree's path from the root (at the seed) to its
 * section nearest to the report's last landmark (the celiac level): as far
 * along the aorta as the tree goes.  (The widest-subtree walk, used before,
 * wanders up and down the braid of skeleton branches that the dissected
 * descending aorta's two channels make.)  Segment indices root first. */
static inline size_t aortic_path(const tt_tree *t, size_t *path_seg, size_t cap)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    size_t far_seg = 0, npath = 0;
    double far_d = INFINITY;
    for (size_t g = 0; g < tt_tree_segment_count(t); ++g)
        for (uint32_t k = 0; k < sg[g].count; ++k) {
            const tt_section *x = sc + sg[g].first + k;
            double d = sqrt((x->c[0] - lm[9][0]) * (x->c[0] - lm[9][0]) +
                            (x->c[1] - lm[9][1]) * (x->c[1] - lm[9][1]) +
                            (x->c[2] - lm[9][2]) * (x->c[2] - lm[9][2]));
            if (d < far_d) {
                far_d = d;
                far_seg = g;
            }
        }
    for (int32_t g = (int32_t)far_seg; g >= 0 && npath < cap; g = sg[g].parent)
        path_seg[npath++] = (size_t)g;
    for (size_t q = 0; q < npath / 2; ++q) {
        size_t tmp = path_seg[q];
        path_seg[q] = path_seg[npath - 1 - q];
        path_seg[npath - 1 - q] = tmp;
    }
    return npath;
}

/* Per landmark: how far the path's nearest section is (mm) and its
 * diameter (twice its radius). */
static inline void landmark_diameters(const tt_tree *t, const size_t *path_seg, size_t npath,
                               double dist[10], double diam[10])
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    for (int l = 0; l < 10; ++l) {
        dist[l] = INFINITY;
        diam[l] = 0;
        for (size_t q = 0; q < npath; ++q)
            for (uint32_t k = 0; k < sg[path_seg[q]].count; ++k) {
                const tt_section *x = sc + sg[path_seg[q]].first + k;
                double d = sqrt((x->c[0] - lm[l][0]) * (x->c[0] - lm[l][0]) +
                                (x->c[1] - lm[l][1]) * (x->c[1] - lm[l][1]) +
                                (x->c[2] - lm[l][2]) * (x->c[2] - lm[l][2]));
                if (d < dist[l]) {
                    dist[l] = d;
                    diam[l] = 2.0 * x->r;
                }
            }
    }
}

/* The chest CTA's masks of the aorta and its three supra-aortic branches. */
static const char *const chest_mask_names[4] = {"aorta", "brachiocephalic_trunk",
                                                "common_carotid_artery_left",
                                                "subclavian_artery_left"};


/* A tracked tree's quality: how noisy the raw tree of extraction is. */
typedef struct tree_quality_ {
    size_t segments, sections;
    double length_mm;
    size_t short_segments;   /* shorter than 2 mean radii of their own       */
    size_t leaves, spurs;    /* leaves; of them shorter than 2 joint radii   */
    double rough_median, rough_p95; /* |r_i - r_i+1| / mean r along segments */
    double ratio_median, ratio_max; /* max/min radius within a segment       */
    size_t touching;         /* slab pairs of branches touching away from a
                                joint (tt_prepare_precondition_violations,
                                clearance 1.25, zone 4 joint radii): what
                                preparation's verification removes branches for */
} tree_quality_;

static inline int cmp_double_(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile of v[n] (sorts v); 0 for n = 0. */
static inline double quantile_(double *v, size_t n, double q)
{
    if (!n)
        return 0;
    qsort(v, n, sizeof *v, cmp_double_);
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return v[i < n ? i : n - 1];
}

/* 0, or 1 when out of memory. */
static inline int tree_quality(tt_context *ctx, const tt_tree *t, tree_quality_ *q)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    memset(q, 0, sizeof *q);
    q->segments = tt_tree_segment_count(t);
    q->sections = tt_tree_section_count(t);
    double *rough = malloc((q->sections + 1) * sizeof *rough),
           *ratio = malloc((q->segments + 1) * sizeof *ratio);
    size_t npairs = 0;
    if (!rough || !ratio) {
        free(rough);
        free(ratio);
        return 1;
    }
    for (size_t s = 0; s < q->segments; ++s) {
        double len = 0, rsum = 0, rmin = INFINITY, rmax = 0;
        for (uint32_t k = 0; k < sg[s].count; ++k) {
            const tt_section *x = sc + sg[s].first + k;
            rsum += x->r;
            rmin = fmin(rmin, x->r);
            rmax = fmax(rmax, x->r);
            if (k == 0)
                continue;
            len += sqrt((x->c[0] - x[-1].c[0]) * (x->c[0] - x[-1].c[0]) +
                        (x->c[1] - x[-1].c[1]) * (x->c[1] - x[-1].c[1]) +
                        (x->c[2] - x[-1].c[2]) * (x->c[2] - x[-1].c[2]));
            rough[npairs++] = fabs(x->r - x[-1].r) / (0.5 * (x->r + x[-1].r));
        }
        q->length_mm += len;
        q->short_segments += len < 2.0 * rsum / sg[s].count;
        ratio[s] = rmax / rmin;
        if (sg[s].first_child < 0 && sg[s].parent >= 0) {
            q->leaves++;
            q->spurs += len < 2.0 * sc[sg[s].first].r;
        }
    }
    q->rough_median = quantile_(rough, npairs, 0.5);
    q->rough_p95 = quantile_(rough, npairs, 0.95);
    q->ratio_median = quantile_(ratio, q->segments, 0.5);
    q->ratio_max = q->segments ? ratio[q->segments - 1] : 0;
    q->touching = tt_prepare_precondition_violations(ctx, t, 1.25, 4.0);
    free(rough);
    free(ratio);
    return q->touching == SIZE_MAX;
}

#endif /* TT_CHEST_FIXTURE_H */
