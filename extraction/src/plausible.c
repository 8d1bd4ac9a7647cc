/* Warnings for an extraction result that is not plausible (extract_internal.h):
 * a clean mesh of the wrong thing must not pass without a word.  Each
 * warning goes to the context (stderr and report.json) and is counted in
 * stats->warnings. */
#include "extract_internal.h"

#include <stdarg.h>
#include <stdio.h>

#define LUMEN_SHARE_MAX 0.12 /* a lumen above this share of the box has leaked */
#define BONE_SHELL_WARN 0.3  /* the lumen's wall mostly next to bone          */
#define THIN_SHARE_MAX 0.10  /* sections below half a voxel / radius_min      */
#define WIRE_MM 50.0         /* a tree this long ...                          */
#define WIRE_RADIUS_VOX 1.0  /* ... with a median radius below this (voxels)  */
#define KEPT_MIN 0.25        /* the tree's tube volume against the lumen's    */

static void warn(tt_context *ctx, tt_extract_stats *s, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    tt_warn(ctx, "extract: %s", buf);
    s->warnings++;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

tt_status tt_extract_plausibility_(tt_context *ctx, const tt_grid_ *g, const tt_tree *tree,
                                   const tt_extract_options *o, double volume_voxels,
                                   tt_extract_stats *stats)
{
    const double h = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
    const double vmm = g->spacing[0] * g->spacing[1] * g->spacing[2];
    const tt_segment *seg = tt_tree_segments(tree);
    const tt_section *sec = tt_tree_sections(tree);
    size_t nseg = tt_tree_segment_count(tree), nsec = 0, thin = 0;
    double length = 0, tube = 0;
    for (size_t s = 0; s < nseg; ++s)
        nsec += seg[s].count - (seg[s].parent >= 0);
    double *r = malloc((nsec ? nsec : 1) * sizeof *r);
    size_t k = 0;
    for (size_t s = 0; s < nseg; ++s)
        for (uint32_t q = seg[s].parent >= 0; q < seg[s].count; ++q) {
            const tt_section *a = &sec[seg[s].first + q];
            if (r)
                r[k++] = a->r;
            thin += a->r < 0.5 * h || a->r < o->radius_min_mm;
            if (q > 0) {
                const tt_section *p = a - 1;
                double L = tt_dist3_(a->c, p->c);
                length += L;
                tube += M_PI / 3.0 * L * (a->r * a->r + a->r * p->r + p->r * p->r);
            }
        }
    double rmed = 0;
    if (r && k) {
        qsort(r, k, sizeof *r, cmp_double);
        rmed = r[k / 2];
    }
    free(r);
    if (nsec && (double)thin > THIN_SHARE_MAX * (double)nsec)
        warn(ctx, stats, "%zu of %zu cross-sections have a radius below half a voxel (%.2f mm) "
             "or below --radius-min (%.2f mm): the tree may trace noise or a wire",
             thin, nsec, 0.5 * h, o->radius_min_mm);
    if (length > WIRE_MM && rmed < WIRE_RADIUS_VOX * h)
        warn(ctx, stats, "the tree is %.0f mm long with a median radius of %.2f mm (below one "
             "voxel): a long thin wire, not a vessel of the study?", length, rmed);
    if (stats->bone_shell > BONE_SHELL_WARN)
        warn(ctx, stats, "%.0f %% of the lumen's wall lies next to bone: the tree may lie in "
             "bone, not in a vessel", 100.0 * stats->bone_shell);
    if (volume_voxels > 0 && (double)stats->lumen_voxels > LUMEN_SHARE_MAX * volume_voxels)
        warn(ctx, stats, "the lumen is %.1f %% of the volume: growth has probably leaked into "
             "tissue or organs", 100.0 * (double)stats->lumen_voxels / volume_voxels);
    double lumen_mm3 = (double)stats->lumen_voxels * vmm;
    const int lost = lumen_mm3 > 0 && tube < KEPT_MIN * lumen_mm3;
    if (lost)
        warn(ctx, stats, "the tree's tubes hold %.0f %% of the lumen's volume: a main vessel "
             "may have been lost between the skeleton and the tree", 100.0 * tube / lumen_mm3);
    /* Not a vessel tree at all: a lumen the tubes do not describe (a sheet,
     * a rim, a shell) traced by wires no scanner resolves.  Found by the
     * automatic search (no seed, no band given), it is refused rather than
     * meshed; a seed or a band the user gives is honoured with the warnings. */
    const int automatic = !o->has_seed && !isfinite(o->lumen_low_hu) && !isfinite(o->lumen_high_hu);
    if (automatic && lost && nsec && (double)thin > THIN_SHARE_MAX * (double)nsec)
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        "no vessel found: the most vessel-like structure is not a tube tree (%zu of "
                        "%zu cross-sections below half a voxel, its tubes %.0f %% of the lumen it "
                        "was grown in: a sheet, rim or bone edge, not a vessel); a --seed in a "
                        "vessel or --lumen-low/--lumen-high force a run",
                        thin, nsec, 100.0 * tube / lumen_mm3);
    return TT_OK;
}
