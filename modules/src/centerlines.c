/* Centerline files through the VTK adapter: VMTK .vtp -> tree (paths split
 * where they part, tt_tree_from_paths) and tree -> VMTK-style .vtp (one
 * polyline per segment, joint copies included, radius as
 * MaximumInscribedSphereRadius).  Units are kept as given. */
#include "tubetree/modules.h"
#include "vtk_centerlines.h"
#include "vtk_isolated.h"

#include <math.h>
#include <string.h>

static double dist_sections(const tt_section *a, const tt_section *b)
{
    double dx = a->c[0] - b->c[0], dy = a->c[1] - b->c[1], dz = a->c[2] - b->c[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

tt_status tt_vmtk_read(tt_context *ctx, const char *path, const char *radius_array,
                       double tolerance, tt_tree **out)
{
    *out = NULL;
    size_t n = 0, *off = NULL;
    double *xyz = NULL, *r = NULL;
    tt_status st = tt_vtk_read_lines_guarded_(ctx, path, radius_array, &n, &off, &xyz, &r);
    if (!st)
        st = tt_tree_from_paths(ctx, path, n, off, xyz, r, tolerance, out);
    tt_free(ctx, off);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    return st;
}

/* VMTK's layout after vmtkbranchextractor: centerline c runs from the root
 * to leaf c; it is cut into one tract (line cell) per tree segment on the way,
 * each with all its cross-sections (a tract starts at the joint where the
 * previous one ended).  GroupIds is the segment index -- the surface's
 * SegmentId when the surface was tiled from this tree, else groups[] of
 * tt_tree_group_ids -- so tracts of different centerlines running through the
 * same segment share their group.  Blanking is 0 everywhere (joints are points
 * here, not bifurcation tracts).  Abscissas: arc length from the root along
 * the centerline.  The reader (tt_vtk_read_lines) joins the tracts again, so
 * tt_vmtk_read gives the same tree back. */
tt_status tt_vmtk_write_space(tt_context *ctx, const tt_tree *tree, const char *path,
                              const char *space)
{
    return tt_vmtk_write_groups(ctx, tree, NULL, path, space);
}

/* The most common of the tiled segments nearest to the sections of fit
 * segment i (its joint copy left out), -1 when none of them is on the tiled
 * tubes.  votes[] is zero on entry and on return. */
static int32_t group_of(const tt_ideal *id, const tt_tree *fit, size_t i, uint32_t *votes,
                        size_t ntiled)
{
    const tt_segment *g = &tt_tree_segments(fit)[i];
    const tt_section *s = tt_tree_sections(fit) + g->first;
    uint32_t from = g->parent >= 0 && g->count > 1 ? 1 : 0, best_votes = 0;
    int32_t best = -1;
    for (uint32_t pass = 0; pass < 2; pass++) {
        for (uint32_t j = from; j < g->count; j++) {
            tt_ideal_info info;
            double d = tt_ideal_distance(id, s[j].c, &info);
            if (d > 0.25 * s[j].r || info.segment < 0 || (size_t)info.segment >= ntiled)
                continue; /* off the tiled surface (a branch preparation removed) */
            uint32_t *v = &votes[info.segment];
            if (pass == 0) {
                if (++*v > best_votes || (*v == best_votes && info.segment < best)) {
                    best_votes = *v;
                    best = info.segment;
                }
            } else {
                *v = 0;
            }
        }
    }
    return best;
}

tt_status tt_tree_group_ids(tt_context *ctx, const tt_tree *fit, const tt_tree *tiled,
                            int32_t **groups)
{
    *groups = NULL;
    size_t n = tt_tree_segment_count(fit), nt = tt_tree_segment_count(tiled);
    tt_ideal *id = NULL;
    int32_t *out = tt_calloc(ctx, n ? n : 1, sizeof *out);
    uint32_t *votes = tt_calloc(ctx, nt ? nt : 1, sizeof *votes);
    tt_status st = !out || !votes ? tt_error(ctx, TT_ERR_NOMEM, "centerline groups: out of memory "
                                             "for %zu segments", n)
                                  : tt_ideal_create(ctx, tiled, &id);
    for (size_t i = 0; !st && i < n; i++)
        out[i] = group_of(id, fit, i, votes, nt);
    tt_ideal_destroy(id);
    tt_free(ctx, votes);
    if (st)
        tt_free(ctx, out);
    else
        *groups = out;
    return st;
}

tt_status tt_vmtk_write_groups(tt_context *ctx, const tt_tree *tree, const int32_t *groups,
                               const char *path, const char *space)
{
    int ras = space && !strcmp(space, "RAS");
    size_t nseg = tt_tree_segment_count(tree);
    const tt_segment *g = tt_tree_segments(tree);
    const tt_section *s = tt_tree_sections(tree);
    size_t ncell = 0, total = 0;
    for (size_t i = 0; i < nseg; i++) {
        if (g[i].first_child >= 0)
            continue;
        for (int32_t k = (int32_t)i; k >= 0; k = g[k].parent) {
            ncell++;
            total += g[k].count;
        }
    }
    int32_t *chain = tt_calloc(ctx, nseg ? nseg : 1, sizeof *chain);
    int32_t *ids = tt_calloc(ctx, 4 * (ncell ? ncell : 1), sizeof *ids);
    size_t *off = tt_calloc(ctx, ncell + 1, sizeof *off);
    double *xyz = tt_calloc(ctx, 3 * (total ? total : 1), sizeof *xyz);
    double *r = tt_calloc(ctx, 2 * (total ? total : 1), sizeof *r);
    tt_status st = TT_OK;
    if (!chain || !ids || !off || !xyz || !r) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", path, total);
        goto done;
    }
    int32_t *cid = ids, *tid = ids + ncell, *blank = ids + 2 * ncell, *gid = ids + 3 * ncell;
    double *absc = r + total;
    size_t k = 0, l = 0;
    int32_t centerline = 0;
    for (size_t i = 0; i < nseg; i++) {
        if (g[i].first_child >= 0)
            continue;
        size_t depth = 0;
        for (int32_t q = (int32_t)i; q >= 0; q = g[q].parent)
            chain[depth++] = q;
        double arc = 0;
        for (int32_t tract = 0; depth-- > 0; tract++, l++) {
            const tt_segment *h = &g[chain[depth]];
            off[l] = k;
            cid[l] = centerline;
            tid[l] = tract;
            blank[l] = 0;
            gid[l] = groups ? groups[chain[depth]] : chain[depth];
            for (uint32_t j = 0; j < h->count; j++, k++) {
                const tt_section *x = &s[h->first + j];
                if (j > 0)
                    arc += dist_sections(&s[h->first + j - 1], x);
                xyz[3 * k] = ras ? -x->c[0] : x->c[0];
                xyz[3 * k + 1] = ras ? -x->c[1] : x->c[1];
                xyz[3 * k + 2] = x->c[2];
                r[k] = x->r;
                absc[k] = arc;
            }
        }
        centerline++;
    }
    off[ncell] = k;
    tt_vtk_lines L = {ncell, off, xyz, r, absc, cid, tid, blank, gid, ras ? "RAS" : "LPS", NULL};
    st = tt_vtk_write_centerlines(ctx, path, &L);
done:
    tt_free(ctx, chain);
    tt_free(ctx, ids);
    tt_free(ctx, off);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    return st;
}

tt_status tt_vmtk_write(tt_context *ctx, const tt_tree *tree, const char *path)
{
    return tt_vmtk_write_space(ctx, tree, path, "LPS");
}
