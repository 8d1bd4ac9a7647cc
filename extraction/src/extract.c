/* Vessel extraction: CT volume -> centerline tree (extraction.h, "Vessel
 * extraction").  The steps live in lumen.c, thinning.c, skeleton.c and
 * radii.c; ITK's filters come through itk_filters.h. */
#include "extract_internal.h"
#include "itk_filters.h"

#include <math.h>
#include <string.h>

void tt_extract_options_default(tt_extract_options *o)
{
    memset(o, 0, sizeof *o);
    o->radius_min_mm = 0.5;
    o->radius_max_mm = 20.0;
    o->lumen_low_hu = NAN;
    o->lumen_high_hu = NAN;
    o->use_vesselness = 1;
    o->spur_factor = 2.0;
    o->min_branch_mm = 0.0;
    o->max_trees = 0; /* every tree above the size floor */
    o->close_mm = 0.0;
    o->threads = 2;
    o->widening_factor = 1.6;
    o->outer_wall = 1;
    o->cut_necks = 1;
    o->modality = TT_MODALITY_AUTO;
    o->enhancement_floor_hu = TT_ENHANCEMENT_FLOOR_HU;
}

static double hmin_of(const double s[3]) { return fmin(s[0], fmin(s[1], s[2])); }

/* ITK's signed distance (mm) of mask on g, computed in units of the smallest
 * spacing and scaled back: on an isotropic grid the squared distances are
 * whole numbers, so voxels at equal lattice distance get equal distances
 * whatever the spacing's last digits (in mm, 25 s^2 and 9 s^2 + 16 s^2 round
 * apart unless s is a short binary fraction such as 1.5, and those ties
 * decided spur pruning and branch order: a slice step changed by 2 ppm gave
 * another tree, bench_twins). */
static int distance_mm(const uint8_t *mask, const tt_grid_ *g, int threads, float *d, char *err,
                       size_t errlen)
{
    const double h = hmin_of(g->spacing);
    const double unit[3] = {g->spacing[0] / h, g->spacing[1] / h, g->spacing[2] / h};
    int rc = tt_itk_signed_distance(mask, g->dim, unit, threads, d, err, errlen);
    if (rc == 0) {
        const size_t n = tt_grid_count_(g);
        for (size_t i = 0; i < n; ++i)
            d[i] = (float)((double)d[i] * h);
    }
    return rc;
}

/* Sub-box [lo, lo+dim) of a g-sized buffer. */
static void crop(const tt_grid_ *g, const void *src, size_t elem, const size_t lo[3],
                 const size_t dim[3], void *dst)
{
    for (size_t z = 0; z < dim[2]; ++z)
        for (size_t y = 0; y < dim[1]; ++y)
            memcpy((char *)dst + elem * (dim[0] * (y + dim[1] * z)),
                   (const char *)src + elem * tt_grid_index_(g, lo[0], lo[1] + y, lo[2] + z),
                   elem * dim[0]);
}

static void sub_grid(const tt_grid_ *g, const size_t lo[3], const size_t dim[3], tt_grid_ *s)
{
    *s = *g;
    double ijk[3] = {(double)lo[0], (double)lo[1], (double)lo[2]};
    tt_grid_to_lps_(g, ijk, s->origin);
    memcpy(s->dim, dim, sizeof s->dim);
}

/* Bounding box of mask != 0, grown by pad and clipped to g; 0 if empty. */
static int mask_box(const tt_grid_ *g, const uint8_t *m, size_t pad, size_t lo[3], size_t dim[3])
{
    size_t a[3] = {SIZE_MAX, SIZE_MAX, SIZE_MAX}, b[3] = {0, 0, 0};
    int any = 0;
    for (size_t z = 0; z < g->dim[2]; ++z)
        for (size_t y = 0; y < g->dim[1]; ++y) {
            const uint8_t *row = m + tt_grid_index_(g, 0, y, z);
            for (size_t x = 0; x < g->dim[0]; ++x)
                if (row[x]) {
                    size_t p[3] = {x, y, z};
                    for (int k = 0; k < 3; ++k) {
                        if (p[k] < a[k]) a[k] = p[k];
                        if (p[k] > b[k]) b[k] = p[k];
                    }
                    any = 1;
                }
        }
    if (!any)
        return 0;
    for (int k = 0; k < 3; ++k) {
        lo[k] = a[k] > pad ? a[k] - pad : 0;
        size_t hi = b[k] + pad < g->dim[k] ? b[k] + pad : g->dim[k] - 1;
        dim[k] = hi - lo[k] + 1;
    }
    return 1;
}

static int cmp_float(const void *x, const void *y)
{
    float a = *(const float *)x, b = *(const float *)y;
    return (a > b) - (a < b);
}

/* A vessel tree narrows away from its root; where the lumen becomes much
 * wider than the narrowest piece on its way back to the root, and wider
 * than any of them, it has run through a neck (a valve, a partial-volume
 * contact) into a chamber or a neighbouring vessel.  (Behind a stenosis, or
 * a true lumen squeezed by a dissection, a vessel widens again, but not
 * beyond its width upstream.)  Each branch is read in pieces about two
 * radii long; a piece's width is the median distance-map radius of its
 * voxels, and only pieces at least as long as their width set the
 * narrowest and widest references (shorter ones lie in junctions).  The
 * reference starts at the seed, else at the root.  At the seed it is the
 * vessel's radius there: the deepest skeleton voxel whose inscribed ball
 * holds the seed (the root is the seed's nearest skeleton end, which may be
 * a short spur into the wall: its voxels, and the branches between it and
 * the seed's voxel, say nothing and are not read).
 * At a piece wider than factor x the narrowest and than the widest the
 * branch ends, and its descendants go.  Branches are in parent-before-
 * child order, so one pass decides and one compacts. */
static tt_status prune_widening(tt_context *ctx, const tt_grid_ *g, const float *dist,
                                double factor, int has_root, const double root_ijk[3],
                                tt_branches_ *br, size_t *pruned)
{
    const size_t nb = br->nbranch;
    const double h = hmin_of(g->spacing);
    *pruned = 0;
    if (!(factor > 0) || nb == 0)
        return TT_OK;
    float *narrow = tt_alloc(ctx, nb * sizeof *narrow), *widest = tt_alloc(ctx, nb * sizeof *widest),
          *buf = NULL;
    int32_t *map = tt_alloc(ctx, nb * sizeof *map);
    uint8_t *ended = tt_alloc(ctx, nb);
    size_t maxc = 0;
    for (size_t b = 0; b < nb; ++b)
        maxc = br->count[b] > maxc ? br->count[b] : maxc;
    buf = tt_alloc(ctx, (maxc + 1) * sizeof *buf);
    if (!narrow || !widest || !map || !ended || !buf) {
        tt_free(ctx, narrow);
        tt_free(ctx, widest);
        tt_free(ctx, map);
        tt_free(ctx, ended);
        tt_free(ctx, buf);
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for %zu branches", nb);
    }
    /* the seed's voxel: branch sb, index sq (sb and the branches between
     * it and the root are marked upstream, ended[] = 2, for the pass) */
    size_t sb = SIZE_MAX, sq = 0;
    if (has_root) {
        double best_in = -1.0, best_in_d2 = INFINITY, best_d2 = INFINITY;
        size_t nb_ = SIZE_MAX, nq = 0;
        for (size_t b = 0; b < nb; ++b) {
            if (br->tree[b] != br->tree[0])
                continue;
            const size_t *v = br->vox + br->first[b];
            for (size_t q = 0; q < br->count[b]; ++q) {
                double d2 = 0;
                size_t c[3] = {v[q] % g->dim[0], (v[q] / g->dim[0]) % g->dim[1],
                               v[q] / (g->dim[0] * g->dim[1])};
                for (int a = 0; a < 3; ++a)
                    d2 += ((double)c[a] - root_ijk[a]) * ((double)c[a] - root_ijk[a]) *
                          g->spacing[a] * g->spacing[a];
                double r = (double)dist[v[q]] + 0.5 * h;
                if (d2 <= r * r && ((double)dist[v[q]] > best_in ||
                                    ((double)dist[v[q]] == best_in && d2 < best_in_d2))) {
                    best_in = dist[v[q]]; /* the deepest, of equals the nearest */
                    best_in_d2 = d2;
                    sb = b;
                    sq = q;
                }
                if (d2 < best_d2) {
                    best_d2 = d2;
                    nb_ = b;
                    nq = q;
                }
            }
        }
        if (sb == SIZE_MAX) { /* the seed in no inscribed ball: the nearest voxel */
            sb = nb_;
            sq = nq;
        }
    }
    for (size_t b = 0; b < nb; ++b)
        ended[b] = 0;
    for (size_t b = sb; b < nb;) {
        ended[b] = 2;
        b = br->parent[b] >= 0 ? (size_t)br->parent[b] : SIZE_MAX;
    }
    size_t kept = 0, nvox = 0;
    for (size_t b = 0; b < nb; ++b) {
        int32_t p = br->parent[b];
        const size_t *v = br->vox + br->first[b], count = br->count[b];
        int upstream = ended[b] == 2;
        ended[b] = 0;
        if (p >= 0 && (map[p] < 0 || ended[p])) {
            map[b] = -1;
            continue;
        }
        size_t k = p >= 0 ? 1 : 0;
        float nar, wid;
        if (upstream) {
            nar = wid = dist[br->vox[br->first[sb] + sq]];
            k = b == sb ? sq : count; /* read from the seed on */
        } else if (p >= 0) {
            nar = narrow[p];
            wid = widest[p];
        } else {
            nar = wid = dist[v[0]];
        }
        size_t end = count;
        while (k < count) {
            size_t len = (size_t)tt_ceil_tol_(2.0 * (double)dist[v[k]] / h);
            if (len < 3)
                len = 3;
            size_t e = k + len < count ? k + len : count, m = 0;
            for (size_t q = k; q < e; ++q)
                buf[m++] = dist[v[q]];
            qsort(buf, m, sizeof *buf, cmp_float);
            float w = buf[m / 2];
            if ((double)w > factor * (double)nar && w > wid) {
                end = k;
                break;
            }
            if ((double)m * h >= (double)w) {
                nar = w < nar ? w : nar;
                wid = w > wid ? w : wid;
            }
            k = e;
        }
        narrow[b] = nar;
        widest[b] = wid;
        if (end < count) {
            ended[b] = 1;
            if (end < 2) {
                map[b] = -1;
                continue;
            }
            br->count[b] = end;
        }
        map[b] = (int32_t)kept++;
    }
    for (size_t b = 0; b < nb; ++b) { /* compact in place: kept indices only decrease */
        if (map[b] < 0)
            continue;
        size_t nbi = (size_t)map[b];
        size_t first = br->first[b], count = br->count[b];
        memmove(br->vox + nvox, br->vox + first, count * sizeof *br->vox);
        br->parent[nbi] = br->parent[b] >= 0 ? map[br->parent[b]] : -1;
        br->tree[nbi] = br->tree[b];
        br->first[nbi] = nvox;
        br->count[nbi] = count;
        nvox += count;
    }
    *pruned = nb - kept;
    br->nbranch = kept;
    br->nvox = nvox;
    tt_free(ctx, narrow);
    tt_free(ctx, widest);
    tt_free(ctx, map);
    tt_free(ctx, ended);
    tt_free(ctx, buf);
    return TT_OK;
}

/* Distance map, thinning, skeleton tree and sections of a lumen on g, with
 * the boundary field f (f > level inside). */
static tt_status centerlines(tt_context *ctx, const tt_grid_ *g0, const uint8_t *lumen0,
                             const float *f0, float level, const tt_extract_options *o,
                             int has_root, const double root_ijk0[3], double widening,
                             tt_outer_wall_ *outer, tt_tree *tree, tt_extract_stats *stats)
{
    tt_status st = TT_OK;
    size_t lo[3], dim[3];
    if (!mask_box(g0, lumen0, 4, lo, dim))
        return tt_error(ctx, TT_ERR_NOT_FOUND, "extract: the lumen is empty");
    tt_grid_ g;
    sub_grid(g0, lo, dim, &g);
    size_t n = tt_grid_count_(&g);
    uint8_t *lumen = tt_alloc(ctx, n), *skel = tt_alloc(ctx, n);
    float *f = tt_alloc(ctx, n * sizeof *f), *dist = tt_alloc(ctx, n * sizeof *dist);
    tt_branches_ br;
    memset(&br, 0, sizeof br);
    if (!lumen || !skel || !f || !dist) {
        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for a %zux%zux%zu lumen box",
                      dim[0], dim[1], dim[2]);
        goto done;
    }
    crop(g0, lumen0, 1, lo, dim, lumen);
    crop(g0, f0, sizeof *f, lo, dim, f);
    double t = tt_now_();
    char err[512];
    int r_ = distance_mm(lumen, &g, o->threads, dist, err, sizeof err);
    if (r_ != 0) {
        st = tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                      "ITK signed Maurer distance failed: %s", err);
        goto done;
    }
    stats->seconds_distance += tt_now_() - t;
    t = tt_now_();
    memcpy(skel, lumen, n);
    st = tt_thin(ctx, g.dim, skel, &stats->skeleton_voxels);
    if (st != TT_OK)
        goto done;
    stats->seconds_thinning += tt_now_() - t;
    t = tt_now_();
    tt_skeleton_params_ sp;
    memset(&sp, 0, sizeof sp);
    sp.spur_factor = o->spur_factor;
    sp.min_branch_mm = o->min_branch_mm;
    sp.max_trees = o->max_trees;
    sp.has_root = has_root;
    if (has_root)
        for (int a = 0; a < 3; ++a)
            sp.root_ijk[a] = root_ijk0[a] - (double)lo[a];
    st = tt_skeleton_branches_(ctx, &g, skel, dist, &sp, &br);
    if (st != TT_OK)
        goto done;
    if (widening > 0) {
        size_t cut = 0;
        st = prune_widening(ctx, &g, dist, widening, has_root, sp.root_ijk, &br, &cut);
        if (st != TT_OK)
            goto done;
        stats->widening_pruned += cut;
    }
    stats->spurs_pruned += br.spurs_pruned;
    stats->cycles_broken += br.cycles_broken;
    stats->trees = br.trees;
    stats->seconds_graph += tt_now_() - t;
    t = tt_now_();
    {   /* the tracked tree, then cleaned into `tree` (tree_clean.c) */
        tt_tree *raw = NULL;
        tt_clean_stats_ cs;
        st = tt_tree_create(ctx, &raw);
        if (st == TT_OK)
            st = tt_branches_to_tree_(ctx, &g, &br, dist, f, level, o->modality == TT_MODALITY_MR
                                      || o->modality == TT_MODALITY_UNKNOWN, outer, raw);
        if (st == TT_OK)
            st = tt_tree_clean_(ctx, raw, hmin_of(g.spacing), tree, &cs);
        if (st == TT_OK) {
            stats->leaves_swallowed += cs.leaves_swallowed;
            stats->roots_remeasured += cs.roots_remeasured;
        }
        tt_tree_destroy(raw);
    }
    stats->seconds_centerline += tt_now_() - t;
    if (st == TT_OK && tt_tree_segment_count(tree) == 0)
        st = tt_error(ctx, TT_ERR_NOT_FOUND, "extract: the lumen (%zu voxels) has no centerline "
                      "longer than one voxel", stats->lumen_voxels);
done:
    tt_branches_free_(ctx, &br);
    tt_free(ctx, lumen);
    tt_free(ctx, skel);
    tt_free(ctx, f);
    tt_free(ctx, dist);
    return st;
}

static tt_status check_grid(tt_context *ctx, const tt_volume *v, const char *what)
{
    if (!v || v->dim[0] < 3 || v->dim[1] < 3 || v->dim[2] < 3)
        return tt_error(ctx, TT_ERR_INVALID, "extract: %s needs a volume of at least 3x3x3 voxels",
                        what);
    for (int a = 0; a < 3; ++a)
        if (!(v->spacing[a] > 0) || !isfinite(v->spacing[a]))
            return tt_error(ctx, TT_ERR_INVALID, "extract: %s: spacing[%d] = %g is not positive",
                            what, a, v->spacing[a]);
    return TT_OK;
}

static void grid_of(const tt_volume *v, tt_grid_ *g)
{
    memcpy(g->dim, v->dim, sizeof g->dim);
    memcpy(g->origin, v->origin, sizeof g->origin);
    memcpy(g->spacing, v->spacing, sizeof g->spacing);
    tt_grid_snap_spacing_(g->spacing);
    memcpy(g->direction, v->direction, sizeof g->direction);
}

tt_status tt_mask_centerlines(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                              const tt_extract_options *opt, tt_tree **out,
                              tt_extract_stats *stats_out)
{
    tt_extract_options o;
    if (opt)
        o = *opt;
    else
        tt_extract_options_default(&o);
    tt_extract_stats stats;
    memset(&stats, 0, sizeof stats);
    double t0 = tt_now_();
    tt_status st = check_grid(ctx, grid, "tt_mask_centerlines");
    if (st != TT_OK)
        return st;
    if (!mask || !out)
        return tt_error(ctx, TT_ERR_USAGE, "extract: tt_mask_centerlines needs a mask and out");
    *out = NULL;
    tt_grid_ g;
    grid_of(grid, &g);
    size_t n = tt_grid_count_(&g);
    float *f = tt_alloc(ctx, n * sizeof *f);
    uint8_t *m = tt_alloc(ctx, n);
    if (!f || !m) {
        tt_free(ctx, f);
        tt_free(ctx, m);
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for %zu voxels", n);
    }
    for (size_t i = 0; i < n; ++i) {
        m[i] = mask[i] != 0;
        f[i] = (float)m[i];
        stats.lumen_voxels += m[i];
    }
    double root[3] = {0, 0, 0};
    if (o.has_seed && !tt_grid_from_lps_(&g, o.seed, root))
        o.has_seed = 0;
    tt_tree *tree = NULL;
    st = tt_tree_create(ctx, &tree);
    if (st == TT_OK)
        st = centerlines(ctx, &g, m, f, 0.5f, &o, o.has_seed, root, 0.0, NULL, tree, &stats);
    size_t ends = 0; /* the tree to the mask's ends (mask_wall.c) */
    if (st == TT_OK)
        st = tt_mask_extend_ends_(ctx, grid, m, &tree, &ends);
    tt_free(ctx, f);
    tt_free(ctx, m);
    if (st != TT_OK) {
        tt_tree_destroy(tree);
        return st;
    }
    stats.branches = tt_tree_segment_count(tree);
    stats.seconds_total = tt_now_() - t0;
    if (stats_out)
        *stats_out = stats;
    *out = tree;
    return TT_OK;
}

/* Chambers and other blobs wider than the widest vessel: where the lumen is
 * deeper than r_max (distance map), that core and everything within
 * r_max + 1.5 voxels of it leaves the lumen; the seeds' components stay.
 * A seed inside such a blob keeps the lumen as it was. */
static tt_status cut_wide(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen, double r_max,
                          int threads, const size_t *seeds, size_t nseeds, size_t *voxels,
                          tt_extract_stats *stats)
{
    const size_t n = tt_grid_count_(g);
    float *d = tt_alloc(ctx, n * sizeof *d);
    uint8_t *keep = tt_alloc(ctx, n);
    tt_status st = TT_OK;
    char err[512];
    if (!d || !keep) {
        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the wide-blob cut");
        goto done;
    }
    int r_ = distance_mm(lumen, g, threads, d, err, sizeof err);
    if (r_ != 0) {
        st = tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                      "ITK signed Maurer distance failed: %s", err);
        goto done;
    }
    size_t ncore = 0;
    for (size_t i = 0; i < n; ++i) {
        keep[i] = d[i] > r_max;
        ncore += keep[i];
    }
    if (!ncore)
        goto done;
    r_ = distance_mm(keep, g, threads, d, err, sizeof err);
    if (r_ != 0) {
        st = tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                      "ITK signed Maurer distance failed: %s", err);
        goto done;
    }
    double reach = r_max + 1.5 * hmin_of(g->spacing);
    for (size_t i = 0; i < n; ++i)
        keep[i] = lumen[i] && !(d[i] > -reach);
    size_t left = 0;
    st = tt_lumen_keep_components_(ctx, g, keep, seeds, nseeds, &left);
    if (st == TT_OK && left > 0) {
        memcpy(lumen, keep, n);
        stats->wide_removed = *voxels - left;
        *voxels = left;
    }
done:
    tt_free(ctx, d);
    tt_free(ctx, keep);
    return st;
}

/* Morphological closing by radius r (two distance maps): bridges thin dark
 * gaps inside a lumen (a dissection flap, a wire, noise) so that it is one
 * tube.  Voxels it adds get a field value just above the boundary level, so
 * that radii measured on the field see through the gap. */
static tt_status close_lumen(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen, float *f,
                             float level, double r, int threads)
{
    const size_t n = tt_grid_count_(g);
    float *d = tt_alloc(ctx, n * sizeof *d);
    uint8_t *m = tt_alloc(ctx, n);
    tt_status st = TT_OK;
    char err[512];
    if (!d || !m) {
        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the closing");
        goto done;
    }
    double h = hmin_of(g->spacing);
    int rc = distance_mm(lumen, g, threads, d, err, sizeof err);
    if (rc != 0)
        goto itk;
    for (size_t i = 0; i < n; ++i)
        m[i] = lumen[i] || d[i] >= -(float)r; /* dilation */
    rc = distance_mm(m, g, threads, d, err, sizeof err);
    if (rc != 0)
        goto itk;
    for (size_t i = 0; i < n; ++i) {
        int in = lumen[i] || (m[i] && d[i] >= (float)(r - 0.5 * h)); /* erosion */
        if (in && !lumen[i] && !(f[i] > level))
            f[i] = level + 1.0f;
        lumen[i] = (uint8_t)in;
    }
    goto done;
itk:
    st = tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                  "ITK signed Maurer distance failed: %s", err);
done:
    tt_free(ctx, d);
    tt_free(ctx, m);
    return st;
}


tt_status tt_extract(tt_context *ctx, const tt_volume *vol, const tt_extract_options *opt,
                     tt_tree **out, tt_extract_stats *stats_out)
{
    tt_extract_options o;
    if (opt)
        o = *opt;
    else
        tt_extract_options_default(&o);
    if (o.threads <= 0)
        o.threads = 2;

    tt_extract_stats stats;
    memset(&stats, 0, sizeof stats);
    double t0 = tt_now_();
    tt_status st = check_grid(ctx, vol, "tt_extract");
    if (st != TT_OK)
        return st;
    if (!vol->data || !out)
        return tt_error(ctx, TT_ERR_USAGE, "extract: tt_extract needs voxel data and out");
    if (!(o.radius_min_mm > 0) || !(o.radius_max_mm >= o.radius_min_mm))
        return tt_error(ctx, TT_ERR_USAGE, "extract: radius range %g..%g mm is not valid",
                        o.radius_min_mm, o.radius_max_mm);
    *out = NULL;
    tt_grid_ gv, g;
    grid_of(vol, &gv);
    /* working box */
    size_t lo[3] = {0, 0, 0}, dim[3] = {vol->dim[0], vol->dim[1], vol->dim[2]};
    if (o.has_roi) {
        double a[3] = {INFINITY, INFINITY, INFINITY}, b[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int c = 0; c < 8; ++c) {
            double p[3] = {c & 1 ? o.roi_max[0] : o.roi_min[0], c & 2 ? o.roi_max[1] : o.roi_min[1],
                           c & 4 ? o.roi_max[2] : o.roi_min[2]};
            double ijk[3];
            if (!tt_grid_from_lps_(&gv, p, ijk))
                return tt_error(ctx, TT_ERR_INVALID, "extract: the volume's direction is singular");
            for (int k = 0; k < 3; ++k) {
                a[k] = fmin(a[k], ijk[k]);
                b[k] = fmax(b[k], ijk[k]);
            }
        }
        for (int k = 0; k < 3; ++k) {
            double l = fmax(0.0, floor(a[k])), h = fmin((double)vol->dim[k] - 1, ceil(b[k]));
            if (h - l < 2)
                return tt_error(ctx, TT_ERR_INVALID,
                                "extract: the region of interest misses the volume (axis %d)", k);
            lo[k] = (size_t)l;
            dim[k] = (size_t)(h - l) + 1;
        }
    }
    sub_grid(&gv, lo, dim, &g);
    const size_t n = tt_grid_count_(&g);
    stats.roi_voxels = n;
    float *f = tt_alloc(ctx, n * sizeof *f);
    uint8_t *lumen = tt_alloc(ctx, n);
    tt_tree *tree = NULL;
    if (!f || !lumen) {
        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for a %zux%zux%zu box",
                      dim[0], dim[1], dim[2]);
        goto done;
    }
    {
        tt_grid_ gfull;
        grid_of(vol, &gfull);
        crop(&gfull, vol->data, sizeof *f, lo, dim, f);
    }
    double t = tt_now_();
    double hmin = hmin_of(g.spacing);
    st = tt_smooth_(ctx, &g, f, 0.5 * hmin);
    if (st != TT_OK)
        goto done;
    stats.seconds_smooth = tt_now_() - t;
    t = tt_now_();
    /* what the volume is, then the seed, the band and the lumen (lumen_band.c) */
    tt_intensity_ im;
    st = tt_intensity_classify_(ctx, f, n, vol->meta ? vol->meta->modality : NULL, o.modality, &im);
    if (st != TT_OK)
        goto done;
    stats.modality = im.modality;
    o.modality = im.modality; /* as decided: radii.c's half maximum for MR and unknown units */
    memcpy(stats.modality_why, im.why, sizeof stats.modality_why);
    tt_band_ band;
    size_t core = 0;
    st = tt_lumen_find_(ctx, &g, f, &o, &im, lumen, &core, &band, &stats);
    if (st != TT_OK)
        goto done;
    size_t seed = band.seed;
    float low = band.low, grow_low = band.grow_low, high = band.high;
    int tube_root = band.tube_root;
    size_t seeds[TT_MAX_TREES_] = {seed}, nseeds = 1;
    if (!o.has_seed && tube_root) { /* every tree: the unconnected ones too */
        st = tt_more_trees_(ctx, &g, f, &im, &o, low, high, lumen, &core, seeds, &nseeds,
                            TT_MAX_TREES_, &stats);
        if (st != TT_OK)
            goto done;
    }
    tt_grid_to_lps_(&g, (double[3]){(double)(seed % g.dim[0]), (double)((seed / g.dim[0]) % g.dim[1]),
                                    (double)(seed / (g.dim[0] * g.dim[1]))}, stats.seed_used);
    stats.low_hu = grow_low;
    stats.high_hu = high;
    /* From here on work in the lumen's box (a whole study is mostly not vessel). */
    {
        size_t blo[3], bdim[3];
        size_t pad = 8;
        if (mask_box(&g, lumen, pad, blo, bdim)) {
            tt_grid_ gb;
            sub_grid(&g, blo, bdim, &gb);
            size_t nb = tt_grid_count_(&gb);
            float *fb = tt_alloc(ctx, nb * sizeof *fb);
            uint8_t *lb = tt_alloc(ctx, nb);
            if (!fb || !lb) {
                tt_free(ctx, fb);
                tt_free(ctx, lb);
                st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the lumen box");
                goto done;
            }
            crop(&g, f, sizeof *f, blo, bdim, fb);
            crop(&g, lumen, 1, blo, bdim, lb);
            size_t sx = seed % g.dim[0], sy = (seed / g.dim[0]) % g.dim[1],
                   sz = seed / (g.dim[0] * g.dim[1]);
            seed = tt_grid_index_(&gb, sx - blo[0], sy - blo[1], sz - blo[2]);
            for (size_t k = 0; k < nseeds; ++k) {
                size_t kx = seeds[k] % g.dim[0], ky = (seeds[k] / g.dim[0]) % g.dim[1],
                       kz = seeds[k] / (g.dim[0] * g.dim[1]);
                seeds[k] = tt_grid_index_(&gb, kx - blo[0], ky - blo[1], kz - blo[2]);
            }
            tt_free(ctx, f);
            tt_free(ctx, lumen);
            f = fb;
            lumen = lb;
            g = gb;
        }
    }
    st = cut_wide(ctx, &g, lumen, o.radius_max_mm, o.threads, seeds, nseeds, &core, &stats);
    if (st == TT_OK && o.cut_necks && !(o.outer_wall && im.modality == TT_MODALITY_CT))
        st = tt_lumen_cut_necks_(ctx, &g, lumen, seeds, nseeds, o.threads, &core, &stats.neck_voxels_cut,
                                 &stats.necks_cut);
    if (st != TT_OK)
        goto done;
    stats.lumen_voxels = core;
    stats.low_hu = grow_low;
    st = tt_lumen_fill_holes_(ctx, &g, lumen);
    if (st == TT_OK && o.close_mm > 0)
        st = close_lumen(ctx, &g, lumen, f, low, o.close_mm, o.threads);
    if (st != TT_OK)
        goto done;
    stats.seconds_lumen = tt_now_() - t;
    st = tt_tree_create(ctx, &tree);
    if (st != TT_OK)
        goto done;
    {
        double root[3] = {0, 0, 0};
        if (o.has_seed) {
            tt_grid_from_lps_(&g, o.seed, root);
        } else if (tube_root) {
            root[0] = (double)(seed % g.dim[0]);
            root[1] = (double)((seed / g.dim[0]) % g.dim[1]);
            root[2] = (double)(seed / (g.dim[0] * g.dim[1]));
        }
        /* the outer wall on the whole volume's voxels: a layer around the
         * lumen may reach beyond the lumen's box */
        tt_outer_wall_ ow;
        memset(&ow, 0, sizeof ow);
        ow.g = &gv;
        ow.hu = vol->data;
        ow.lumen_hu = low;
        ow.fat_hu = -30.0f; /* between soft tissue (40-60) and fat (-100) */
        ow.bone_hu = high;
        ow.soft_hu = 80.0f;
        ow.soft_mm = 2.0 * fmax(g.spacing[0], fmax(g.spacing[1], g.spacing[2]));
        ow.layer_max_rel = 0.9;
        ow.thick_min_vox = 2.0;
        ow.thick_min_rel = 0.2;
        st = centerlines(ctx, &g, lumen, f, low, &o, o.has_seed || tube_root, root,
                         im.modality == TT_MODALITY_CT ? o.widening_factor : 0.0,
                         o.outer_wall && im.modality == TT_MODALITY_CT ? &ow : NULL, tree,
                         &stats);
        stats.outer_wall_sections = ow.sections;
    }
done:
    tt_free(ctx, f);
    tt_free(ctx, lumen);
    if (st != TT_OK) {
        tt_tree_destroy(tree);
        return st;
    }
    stats.branches = tt_tree_segment_count(tree);
    st = tt_extract_plausibility_(ctx, &gv, tree, &o, (double)n, &stats);
    if (st != TT_OK) {
        tt_tree_destroy(tree);
        return st;
    }
    stats.seconds_total = tt_now_() - t0;
    if (stats_out)
        *stats_out = stats;
    *out = tree;
    return TT_OK;
}
