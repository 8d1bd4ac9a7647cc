/* tt_tree: segments of circular cross-sections, built from segments or from
 * SWC-like points.  Nothing here recurses: trees may be arbitrarily deep. */
#include "tree_internal.h"
#include "grow_internal.h"

#include <math.h>
#include <string.h>

tt_status tt_tree_create(tt_context *ctx, tt_tree **out)
{
    *out = NULL;
    tt_tree *t = tt_calloc(ctx, 1, sizeof *t);
    if (!t)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory creating a tree");
    t->ctx = ctx;
    *out = t;
    return TT_OK;
}

void tt_tree_destroy(tt_tree *t)
{
    if (!t)
        return;
    tt_free(t->ctx, t->sec);
    tt_free(t->ctx, t->seg);
    tt_free(t->ctx, t->last_child);
    tt_free(t->ctx, t);
}

tt_status tt_tree_reserve_(tt_tree *t, size_t sections, size_t segments)
{
    size_t cs = t->capsec, cg = t->capseg, cl = t->capseg;
    if (!tt_grow_(t->ctx, (void **)&t->sec, &cs, sections, sizeof *t->sec))
        return tt_error(t->ctx, TT_ERR_NOMEM, "out of memory for %zu cross-sections", sections);
    t->capsec = cs;
    if (!tt_grow_(t->ctx, (void **)&t->seg, &cg, segments, sizeof *t->seg) ||
        !tt_grow_(t->ctx, (void **)&t->last_child, &cl, segments, sizeof *t->last_child))
        return tt_error(t->ctx, TT_ERR_NOMEM, "out of memory for %zu segments", segments);
    t->capseg = cg < cl ? cg : cl;
    return TT_OK;
}

int tt_section_valid_(const tt_section *s)
{
    return isfinite(s->c[0]) && isfinite(s->c[1]) && isfinite(s->c[2]) && isfinite(s->r) &&
           s->r > 0;
}

tt_status tt_tree_add_segment(tt_context *ctx, tt_tree *t, int32_t parent, size_t n,
                              const tt_section *sections, int32_t *index)
{
    if (index)
        *index = -1;
    if (parent < -1 || (parent >= 0 && (size_t)parent >= t->nseg))
        return tt_error(ctx, TT_ERR_USAGE, "tt_tree_add_segment: parent %d does not exist",
                        (int)parent);
    if (n < (parent < 0 ? 2u : 1u))
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_tree_add_segment: a %s segment needs at least %d cross-sections",
                        parent < 0 ? "root" : "child", parent < 0 ? 2 : 1);
    for (size_t i = 0; i < n; i++)
        if (!tt_section_valid_(&sections[i]))
            return tt_error(ctx, TT_ERR_INVALID,
                            "cross-section %zu of the new segment has a non-finite centre or a "
                            "radius that is not > 0",
                            i);
    size_t total = n + (parent >= 0);
    if (t->nsec + total > tt_context_limit(ctx, TT_LIMIT_TREE_NODES) || t->nsec + total > UINT32_MAX ||
        t->nseg >= INT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "tree exceeds the limit of %llu cross-sections",
                        (unsigned long long)tt_context_limit(ctx, TT_LIMIT_TREE_NODES));
    tt_status st = tt_tree_reserve_(t, t->nsec + total, t->nseg + 1);
    if (st)
        return st;
    tt_segment *g = &t->seg[t->nseg];
    g->parent = parent;
    g->first_child = -1;
    g->next_sibling = -1;
    g->first = (uint32_t)t->nsec;
    g->count = (uint32_t)total;
    g->source_id = -1;
    if (parent >= 0) {
        const tt_segment *p = &t->seg[parent];
        t->sec[t->nsec++] = t->sec[p->first + p->count - 1];
        g->component = p->component;
        if (p->first_child < 0)
            t->seg[parent].first_child = (int32_t)t->nseg;
        else
            t->seg[t->last_child[parent]].next_sibling = (int32_t)t->nseg;
        t->last_child[parent] = (int32_t)t->nseg;
    } else {
        g->component = (int32_t)t->ncomp++;
    }
    t->last_child[t->nseg] = -1;
    memcpy(&t->sec[t->nsec], sections, n * sizeof *sections);
    t->nsec += n;
    if (index)
        *index = (int32_t)t->nseg;
    t->nseg++;
    return TT_OK;
}

size_t tt_tree_segment_count(const tt_tree *t) { return t->nseg; }
size_t tt_tree_section_count(const tt_tree *t) { return t->nsec; }
size_t tt_tree_component_count(const tt_tree *t) { return t->ncomp; }
const tt_segment *tt_tree_segments(const tt_tree *t) { return t->seg; }
const tt_section *tt_tree_sections(const tt_tree *t) { return t->sec; }

size_t tt_tree_slab_count(const tt_tree *t)
{
    size_t s = 0;
    for (size_t i = 0; i < t->nseg; i++)
        s += t->seg[i].count - 1;
    return s;
}

tt_status tt_tree_clone(tt_context *ctx, const tt_tree *src, tt_tree **out)
{
    tt_tree *t;
    tt_status st = tt_tree_create(ctx, &t);
    if (st)
        return st;
    if ((st = tt_tree_reserve_(t, src->nsec, src->nseg))) {
        tt_tree_destroy(t);
        *out = NULL;
        return st;
    }
    if (src->nsec)
        memcpy(t->sec, src->sec, src->nsec * sizeof *t->sec);
    if (src->nseg) {
        memcpy(t->seg, src->seg, src->nseg * sizeof *t->seg);
        memcpy(t->last_child, src->last_child, src->nseg * sizeof *t->last_child);
    }
    t->nsec = src->nsec;
    t->nseg = src->nseg;
    t->ncomp = src->ncomp;
    *out = t;
    return TT_OK;
}

void tt_tree_scale(tt_tree *t, double s)
{
    for (size_t i = 0; i < t->nsec; i++) {
        t->sec[i].c[0] *= s;
        t->sec[i].c[1] *= s;
        t->sec[i].c[2] *= s;
        t->sec[i].r *= s;
    }
}

/* ---- from SWC-like points ------------------------------------------------ */

static long long point_name(const int64_t *ids, size_t i) { return ids ? (long long)ids[i] : (long long)i; }

tt_status tt_tree_from_points(tt_context *ctx, size_t n, const double *xyz, const double *radius,
                              const int64_t *parent_in, const int64_t *ids, tt_tree **out)
{
    size_t bad;
    return tt_tree_from_points_at_(ctx, n, xyz, radius, parent_in, ids, out, &bad);
}

tt_status tt_tree_from_points_at_(tt_context *ctx, size_t n, const double *xyz,
                                  const double *radius, const int64_t *parent_in,
                                  const int64_t *ids, tt_tree **out, size_t *bad)
{
    *out = NULL;
    *bad = SIZE_MAX;
    const char *what = ids ? "id" : "index";
    if (n > tt_context_limit(ctx, TT_LIMIT_TREE_NODES) || n >= INT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "%zu points exceed the limit of %llu cross-sections", n,
                        (unsigned long long)tt_context_limit(ctx, TT_LIMIT_TREE_NODES));
    if (n == 0)
        return tt_error(ctx, TT_ERR_INVALID, "the tree has no points");
    for (size_t i = 0; i < n; i++) {
        *bad = i;
        if (!isfinite(xyz[3 * i]) || !isfinite(xyz[3 * i + 1]) || !isfinite(xyz[3 * i + 2]))
            return tt_error(ctx, TT_ERR_INVALID, "point %s %lld: coordinates are not finite", what,
                            point_name(ids, i));
        if (!isfinite(radius[i]) || !(radius[i] > 0))
            return tt_error(ctx, TT_ERR_INVALID, "point %s %lld: radius %g is not a finite number > 0",
                            what, point_name(ids, i), radius[i]);
        if (parent_in[i] < -1 || parent_in[i] >= (int64_t)n)
            return tt_error(ctx, TT_ERR_TOPOLOGY, "point %s %lld: its parent does not exist", what,
                            point_name(ids, i));
        if (parent_in[i] == (int64_t)i)
            return tt_error(ctx, TT_ERR_TOPOLOGY, "point %s %lld is its own parent", what,
                            point_name(ids, i));
    }
    *bad = SIZE_MAX;
    tt_status st = TT_OK;
    int32_t *par = tt_alloc(ctx, n * sizeof *par);
    uint32_t *nchild = tt_calloc(ctx, n + 1, sizeof *nchild); /* CSR offsets */
    uint32_t *child = tt_alloc(ctx, n * sizeof *child);
    uint32_t *stack = tt_alloc(ctx, (n + 1) * sizeof *stack);
    int32_t *seg_of_end = tt_alloc(ctx, n * sizeof *seg_of_end);
    uint32_t *fill = tt_alloc(ctx, (n + 1) * sizeof *fill);
    unsigned char *seen = tt_calloc(ctx, n, 1);
    tt_section *buf = NULL;
    size_t bufcap = 0;
    tt_tree *t = NULL;
    if (!par || !nchild || !child || !stack || !seg_of_end || !fill || !seen) {
        st = tt_error(ctx, TT_ERR_NOMEM, "out of memory building a tree of %zu points", n);
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        par[i] = (int32_t)parent_in[i];

    /* Cycle check: every point must reach a root by following parents.
     * Walk each unresolved chain once; seen: 0 unknown, 1 on current walk, 2 ok. */
    for (size_t i = 0; i < n; i++) {
        size_t len = 0;
        int32_t p = (int32_t)i;
        while (p >= 0 && seen[p] == 0) {
            seen[p] = 1;
            stack[len++] = (uint32_t)p;
            p = par[p];
        }
        if (p >= 0 && seen[p] == 1) {
            *bad = (size_t)p;
            st = tt_error(ctx, TT_ERR_TOPOLOGY, "point %s %lld is part of a parent cycle", what,
                          point_name(ids, (size_t)p));
            goto done;
        }
        while (len)
            seen[stack[--len]] = 2;
    }

    /* A root with two or more children has no incoming segment: re-root its
     * tree at a leaf (tubes are undirected) by reversing the parent chain from
     * the first leaf below it.  Said as a warning, never silently. */
    for (size_t i = 0; i < n; i++)
        nchild[i] = 0;
    for (size_t i = 0; i < n; i++)
        if (par[i] >= 0)
            nchild[par[i]]++;
    uint32_t *first_child = fill; /* reused: first child per point, before CSR */
    for (size_t j = 0; j < n; j++)
        first_child[j] = UINT32_MAX;
    for (size_t j = n; j-- > 0;)
        if (par[j] >= 0)
            first_child[par[j]] = (uint32_t)j;
    for (size_t r = 0; r < n; r++) {
        if (par[r] != -1)
            continue;
        if (nchild[r] == 0) {
            *bad = r;
            st = tt_error(ctx, TT_ERR_INVALID,
                          "point %s %lld has neither parent nor children: a tube needs at least "
                          "two points",
                          what, point_name(ids, r));
            goto done;
        }
        if (nchild[r] < 2)
            continue;
        /* find a leaf: follow first children (lowest index) downwards */
        size_t leaf = r;
        while (first_child[leaf] != UINT32_MAX)
            leaf = first_child[leaf];
        tt_warn(ctx, "root point %s %lld has %u children; the tree was re-rooted at leaf %s %lld",
                what, point_name(ids, r), nchild[r], what, point_name(ids, leaf));
        int32_t prev = -1, cur = (int32_t)leaf;
        while (cur >= 0) {
            int32_t up = par[cur];
            if (prev >= 0)
                nchild[prev]++;
            if (up >= 0)
                nchild[up]--;
            par[cur] = prev;
            prev = cur;
            cur = up;
        }
    }

    /* children in CSR form, in input order (deterministic) */
    for (size_t i = 0; i <= n; i++)
        fill[i] = 0;
    for (size_t i = 0; i < n; i++)
        if (par[i] >= 0)
            fill[par[i] + 1]++;
    for (size_t i = 0; i < n; i++)
        fill[i + 1] += fill[i];
    for (size_t i = 0; i <= n; i++)
        nchild[i] = fill[i];
    for (size_t i = 0; i < n; i++)
        if (par[i] >= 0)
            child[fill[par[i]]++] = (uint32_t)i;
#define NCH(i) (nchild[(i) + 1] - nchild[(i)])

    if ((st = tt_tree_create(ctx, &t)))
        goto done;
    if ((st = tt_tree_reserve_(t, n + n / 2 + 2, n / 2 + 2)))
        goto done;
    /* Iterative walk: the stack holds segment start points (roots, joints).
     * seg_of_end[p] = segment that ends at point p. */
    for (size_t r = 0; r < n; r++) {
        if (par[r] != -1)
            continue;
        size_t sp = 0;
        stack[sp++] = (uint32_t)r;
        seg_of_end[r] = -1;
        while (sp) {
            uint32_t s = stack[--sp];
            int32_t parent_seg = seg_of_end[s];
            for (uint32_t k = nchild[s]; k < nchild[s + 1]; k++) {
                size_t len = 0;
                uint32_t p = child[k];
                /* count the run first */
                uint32_t q = p;
                len = 1;
                while (NCH(q) == 1) {
                    q = child[nchild[q]];
                    len++;
                }
                size_t need = len + 1;
                if (need > bufcap) {
                    tt_section *nb = tt_realloc(ctx, buf, need * sizeof *buf);
                    if (!nb) {
                        st = tt_error(ctx, TT_ERR_NOMEM, "out of memory building a tree");
                        goto done;
                    }
                    buf = nb;
                    bufcap = need;
                }
                size_t m = 0;
                if (parent_seg < 0) {
                    memcpy(buf[m].c, &xyz[3 * (size_t)s], sizeof buf[m].c);
                    buf[m++].r = radius[s];
                }
                q = p;
                for (;;) {
                    memcpy(buf[m].c, &xyz[3 * (size_t)q], sizeof buf[m].c);
                    buf[m++].r = radius[q];
                    if (NCH(q) != 1)
                        break;
                    q = child[nchild[q]];
                }
                int32_t idx;
                if (parent_seg < 0 && k > nchild[s]) {
                    /* cannot happen: roots with >= 2 children were re-rooted */
                    st = tt_error(ctx, TT_ERR_INTERNAL, "root with several children");
                    goto done;
                }
                if ((st = tt_tree_add_segment(ctx, t, parent_seg, m, buf, &idx)))
                    goto done;
                t->seg[idx].source_id = point_name(ids, q);
                if (NCH(q) >= 1) {
                    seg_of_end[q] = idx;
                    stack[sp++] = q;
                }
            }
        }
    }
#undef NCH
done:
    tt_free(ctx, par);
    tt_free(ctx, nchild);
    tt_free(ctx, child);
    tt_free(ctx, stack);
    tt_free(ctx, seg_of_end);
    tt_free(ctx, fill);
    tt_free(ctx, seen);
    tt_free(ctx, buf);
    if (st) {
        tt_tree_destroy(t);
        return st;
    }
    *out = t;
    return TT_OK;
}

tt_status tt_tree_to_points(tt_context *ctx, const tt_tree *t, size_t *n, double **xyz,
                            double **radius, int64_t **parent)
{
    *n = 0;
    *xyz = *radius = NULL;
    *parent = NULL;
    size_t npts = t->nsec - (t->nseg - t->ncomp);
    if (t->nseg == 0)
        return TT_OK;
    double *p = tt_calloc(ctx, 3 * npts, sizeof *p);
    double *r = tt_calloc(ctx, npts, sizeof *r);
    int64_t *par = tt_calloc(ctx, npts, sizeof *par);
    int64_t *last = tt_calloc(ctx, t->nseg, sizeof *last); /* point of each segment's end */
    if (!p || !r || !par || !last) {
        tt_free(ctx, p);
        tt_free(ctx, r);
        tt_free(ctx, par);
        tt_free(ctx, last);
        return tt_error(ctx, TT_ERR_NOMEM, "tree to points: out of memory");
    }
    size_t next = 0;
    for (size_t s = 0; s < t->nseg; s++) {
        const tt_segment *g = &t->seg[s];
        /* segments follow their parents (tt_tree_add_segment); a child's
         * first section is its parent's last point */
        int64_t up = g->parent < 0 ? -1 : last[g->parent];
        for (uint32_t k = g->parent < 0 ? 0 : 1; k < g->count; k++) {
            const tt_section *x = &t->sec[g->first + k];
            for (int j = 0; j < 3; j++)
                p[3 * next + (size_t)j] = x->c[j];
            r[next] = x->r;
            par[next] = up;
            up = (int64_t)next++;
        }
        last[s] = up;
    }
    tt_free(ctx, last);
    *n = next;
    *xyz = p;
    *radius = r;
    *parent = par;
    return TT_OK;
}
