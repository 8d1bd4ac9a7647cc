/* Centerline files through the VTK adapter: VMTK .vtp -> tree (paths split
 * where they part, tt_tree_from_paths) and tree -> VMTK-style .vtp (one
 * polyline per segment, joint copies included, radius as
 * MaximumInscribedSphereRadius).  Units are kept as given. */
#include "tubetree/modules.h"
#include "vtk_centerlines.h"

tt_status tt_vmtk_read(tt_context *ctx, const char *path, const char *radius_array,
                       double tolerance, tt_tree **out)
{
    *out = NULL;
    size_t n = 0, *off = NULL;
    double *xyz = NULL, *r = NULL;
    tt_status st = tt_vtk_read_lines(ctx, path, radius_array, &n, &off, &xyz, &r);
    if (!st)
        st = tt_tree_from_paths(ctx, path, n, off, xyz, r, tolerance, out);
    tt_free(ctx, off);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    return st;
}

/* One polyline per leaf, from the root to that leaf (VMTK's layout: the
 * paths share their common part point for point), so that tt_vmtk_read
 * gives the same tree back. */
tt_status tt_vmtk_write(tt_context *ctx, const tt_tree *tree, const char *path)
{
    size_t nseg = tt_tree_segment_count(tree);
    const tt_segment *g = tt_tree_segments(tree);
    const tt_section *s = tt_tree_sections(tree);
    size_t nleaf = 0, total = 0;
    int32_t *chain = tt_calloc(ctx, nseg ? nseg : 1, sizeof *chain);
    if (!chain)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < nseg; i++) {
        if (g[i].first_child >= 0)
            continue;
        nleaf++;
        for (int32_t k = (int32_t)i; k >= 0; k = g[k].parent)
            total += g[k].count - (g[k].parent >= 0 ? 1 : 0);
    }
    size_t *off = tt_calloc(ctx, nleaf + 1, sizeof *off);
    double *xyz = tt_calloc(ctx, 3 * (total ? total : 1), sizeof *xyz);
    double *r = tt_calloc(ctx, total ? total : 1, sizeof *r);
    tt_status st = TT_OK;
    if (!off || !xyz || !r) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", path, total);
        goto done;
    }
    size_t k = 0, l = 0;
    for (size_t i = 0; i < nseg; i++) {
        if (g[i].first_child >= 0)
            continue;
        size_t depth = 0;
        for (int32_t q = (int32_t)i; q >= 0; q = g[q].parent)
            chain[depth++] = q;
        off[l++] = k;
        while (depth-- > 0) {
            const tt_segment *h = &g[chain[depth]];
            for (uint32_t j = h->parent >= 0 ? 1 : 0; j < h->count; j++, k++) {
                const tt_section *x = &s[h->first + j];
                xyz[3 * k] = x->c[0], xyz[3 * k + 1] = x->c[1], xyz[3 * k + 2] = x->c[2];
                r[k] = x->r;
            }
        }
    }
    off[nleaf] = k;
    st = tt_vtk_write_lines(ctx, path, NULL, nleaf, off, xyz, r);
done:
    tt_free(ctx, chain);
    tt_free(ctx, off);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    return st;
}
