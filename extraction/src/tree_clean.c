/* The tracked tree, cleaned (extract_internal.h, tt_tree_clean_).
 *
 * The skeleton of a wide, irregular lumen (a dissected aorta: a crescent
 * true lumen, outer-wall radii on some sections and not on the next) gives
 * a tree of many short segments, spurs along the wall, duplicate channels
 * and radii that jump between neighbouring sections.  Each is repaired here,
 * on the tree in LPS mm, for any tree (a phantom's or a clean vessel's tree
 * keeps its shape: the rules only act on what lies inside other tubes or on
 * radii that disagree with their neighbours):
 *  - free ends: a root's first and a leaf's last sections whose ball lies
 *    inside a ball within two radii along the same path (the tip of a
 *    skeleton path runs into the wall, its radius falling to half a voxel)
 *    are dropped;
 *  - a side branch's root sections inside its parent's tubes (they
 *    measured the parent's lumen) take the branch's own radius, measured
 *    where it leaves those tubes (tree_roots.c);
 *  - radii: a running median over one local radius of arc length (half
 *    width half the median radius of the section and its four neighbours,
 *    so a single wrong section does not set its own window), shrinking
 *    symmetrically at free ends; the window runs on through a joint into
 *    the parent and into the widest child (the vessel's continuation), not
 *    into side branches;
 *  - leaves whose sections lie (80 %) inside the round cones of the rest of
 *    the tree (a ball counts with its centre half its radius inside), with
 *    the smoothed radii, are removed, the thinnest first so that of two
 *    channels inside each other the wider stays;
 *  - a joint left with one child is joined into one segment;
 * in rounds until nothing changes.  Iterative, no recursion. */
#include "tree_clean_internal.h"

#include <math.h>
#include <string.h>

/* A ball counts as inside a tube when this share of its radius is (its
 * centre at least half a radius inside): the ray-median radius of a
 * crescent lumen (a dissected aorta's true lumen, whose horns the skeleton
 * follows) is wider than the crescent, so its balls poke out of the vessel's
 * tube although the channel lies in it. */
#define SWALLOW_SHARE 0.5

/* The running median's window reaches this many local radii either way
 * (one radius in all).  Wider windows vote away real short stretches: on
 * the chest CTA a window of a diameter lowered the proximal descending
 * aorta, where the outer wall is found on few sections, from 32 to 25 mm
 * (the report: 33 mm); the 75 % quantile over a diameter kept it but made
 * the phantoms' radii 1-2 % wider than the truth (median radius error
 * 10.1 % on the anisotropic one; one radius: 9.5 %). */
#define WINDOW_HALF 0.5

/* An inner segment inside the tree goes only where the tubes that hold it
 * are this much wider than it (a thin channel in a wide vessel; at 1.5 the
 * chest CTA's seeded tree lost the wide channel of the mid descending aorta
 * to a narrower one: -29 % there). */
#define INNER_WIDER 2.0

void tt_clean_count_children_(work_ *w)
{
    memset(w->nchild, 0, w->ns * sizeof *w->nchild);
    for (size_t i = 0; i < w->ns; ++i)
        if (w->s[i].alive && w->s[i].parent >= 0)
            w->nchild[w->s[i].parent]++;
}

/* A joint with one child: the child's sections join its parent's segment. */
static tt_status join_chains(work_ *w, size_t *joined)
{
    tt_clean_count_children_(w);
    for (size_t i = 0; i < w->ns; ++i) {
        seg_ *a = &w->s[i];
        while (a->alive && w->nchild[i] == 1) {
            size_t c = 0;
            while (c < w->ns && !(w->s[c].alive && w->s[c].parent == (int32_t)i))
                ++c;
            if (c == w->ns)
                break;
            seg_ *b = &w->s[c];
            if (a->n + b->n > a->cap) {
                size_t cap = 2 * (a->n + b->n);
                pt_ *q = tt_realloc(w->ctx, a->p, cap * sizeof *q);
                if (!q)
                    return tt_error(w->ctx, TT_ERR_NOMEM, "tree cleaning: out of memory");
                a->p = q;
                a->cap = cap;
            }
            memcpy(a->p + a->n, b->p, b->n * sizeof *b->p);
            a->n += b->n;
            b->alive = 0;
            for (size_t k = 0; k < w->ns; ++k)
                if (w->s[k].alive && w->s[k].parent == (int32_t)c)
                    w->s[k].parent = (int32_t)i;
            w->nchild[i] = w->nchild[c];
            (*joined)++;
        }
    }
    return TT_OK;
}

double tt_clean_radius_from_(const seg_ *s, size_t k0)
{
    double v[3];
    size_t m = k0 >= s->n ? 0 : s->n - k0 < 3 ? s->n - k0 : 3;
    for (size_t k = 0; k < m; ++k)
        v[k] = s->p[k0 + k].raw;
    qsort(v, m, sizeof *v, tt_cmp_double_);
    return m ? v[m / 2] : 0;
}

/* cont[i]: the child that continues segment i (the widest at its start). */
static void continuations(work_ *w)
{
    double *best = w->buf; /* ns entries */
    for (size_t i = 0; i < w->ns; ++i) {
        w->cont[i] = -1;
        best[i] = -1;
    }
    for (size_t i = 0; i < w->ns; ++i) {
        const seg_ *s = &w->s[i];
        if (!s->alive || s->parent < 0)
            continue;
        double r = tt_clean_radius_from_(s, 0);
        if (r > best[s->parent]) {
            best[s->parent] = r;
            w->cont[s->parent] = (int32_t)i;
        }
    }
}

/* Drop free-end sections whose ball lies inside a ball within two radii
 * along the path: from the start of root segments, from the end of leaves. */
static size_t trim_ends(work_ *w)
{
    size_t trimmed = 0;
    tt_clean_count_children_(w);
    for (size_t i = 0; i < w->ns; ++i) {
        seg_ *s = &w->s[i];
        if (!s->alive)
            continue;
        for (int end = 0; end < 2; ++end) {
            int is_free = end == 0 ? s->parent < 0 : w->nchild[i] == 0;
            size_t keep = s->parent < 0 ? 2 : 1;
            while (is_free && s->n > keep) {
                size_t q = end == 0 ? 0 : s->n - 1;
                int inside = 0;
                for (size_t j = 1; j < s->n && !inside; ++j) {
                    const pt_ *o = &s->p[end == 0 ? j : s->n - 1 - j];
                    double d = tt_dist3_(s->p[q].c, o->c);
                    if (d > 2.0 * o->raw + 2.0 * w->hmin)
                        break;
                    inside = d + s->p[q].raw <= o->raw;
                }
                if (!inside)
                    break;
                if (end == 0)
                    memmove(s->p, s->p + 1, (s->n - 1) * sizeof *s->p);
                s->n--;
                trimmed++;
            }
        }
    }
    return trimmed;
}

static tt_status chain_room(work_ *w, size_t need)
{
    if (need <= w->chain_cap)
        return TT_OK;
    size_t cap = 2 * need;
    pt_ *c = tt_realloc(w->ctx, w->chain, cap * sizeof *c);
    if (c)
        w->chain = c;
    double *a = tt_realloc(w->ctx, w->arc, cap * sizeof *a);
    if (a)
        w->arc = a;
    double *b = c && a ? tt_realloc(w->ctx, w->buf, (cap > w->ns ? cap : w->ns) * sizeof *b) : NULL;
    if (b)
        w->buf = b;
    if (!c || !a || !b)
        return tt_error(w->ctx, TT_ERR_NOMEM, "tree cleaning: out of memory");
    w->chain_cap = cap;
    return TT_OK;
}

/* Running median of the radii along segment i and its continuation. */
static tt_status smooth_segment(work_ *w, size_t i)
{
    seg_ *s = &w->s[i];
    double rmax = 0;
    for (size_t k = 0; k < s->n; ++k)
        rmax = fmax(rmax, s->p[k].raw);
    const double reach = 2.0 * rmax + 2.0 * w->hmin;
    /* backward through the parents this segment continues: how many */
    size_t nb = 0;
    {
        double len = 0;
        const pt_ *prev = &s->p[0];
        for (int32_t c = (int32_t)i, p = s->parent; p >= 0 && w->cont[p] == c && len < reach;
             c = p, p = w->s[p].parent)
            for (size_t k = w->s[p].n; k-- > 0 && len < reach;) {
                len += tt_dist3_(prev->c, w->s[p].p[k].c);
                prev = &w->s[p].p[k];
                nb++;
            }
    }
    size_t nf = 0;
    {
        double len = 0;
        const pt_ *prev = &s->p[s->n - 1];
        for (int32_t c = w->cont[i]; c >= 0 && len < reach; c = w->cont[c])
            for (size_t k = 0; k < w->s[c].n && len < reach; ++k) {
                len += tt_dist3_(prev->c, w->s[c].p[k].c);
                prev = &w->s[c].p[k];
                nf++;
            }
    }
    size_t m = nb + s->n + nf;
    tt_status st = chain_room(w, m);
    if (st != TT_OK)
        return st;
    {   /* fill: the backward points reversed, own, forward */
        size_t q = nb;
        for (int32_t c = (int32_t)i, p = s->parent; p >= 0 && w->cont[p] == c && q > 0;
             c = p, p = w->s[p].parent)
            for (size_t k = w->s[p].n; k-- > 0 && q > 0;)
                w->chain[--q] = w->s[p].p[k];
        memcpy(w->chain + nb, s->p, s->n * sizeof *s->p);
        q = nb + s->n;
        for (int32_t c = w->cont[i]; c >= 0 && q < m; c = w->cont[c])
            for (size_t k = 0; k < w->s[c].n && q < m; ++k)
                w->chain[q++] = w->s[c].p[k];
    }
    w->arc[0] = 0;
    for (size_t k = 1; k < m; ++k)
        w->arc[k] = w->arc[k - 1] + tt_dist3_(w->chain[k - 1].c, w->chain[k].c);
    for (size_t k = nb; k < nb + s->n; ++k) {
        double v[5];
        size_t a = k >= 2 ? k - 2 : 0, b = k + 2 < m ? k + 2 : m - 1, nv = 0;
        for (size_t q = a; q <= b; ++q)
            v[nv++] = w->chain[q].raw;
        qsort(v, nv, sizeof *v, tt_cmp_double_);
        double half = WINDOW_HALF * v[nv / 2];
        /* symmetric: no farther than the chain reaches on the other side */
        half = fmin(half, fmin(w->arc[k] - w->arc[0], w->arc[m - 1] - w->arc[k]));
        size_t lo = k, hi = k;
        while (lo > 0 && (w->arc[k] - w->arc[lo - 1] <= half || lo == k))
            --lo;
        while (hi + 1 < m && (w->arc[hi + 1] - w->arc[k] <= half || hi == k))
            ++hi;
        size_t nv2 = 0;
        for (size_t q = lo; q <= hi; ++q)
            w->buf[nv2++] = w->chain[q].raw;
        s->p[k - nb].r = tt_median_(w->buf, nv2);
    }
    return TT_OK;
}

static tt_status smooth_radii(work_ *w)
{
    continuations(w);
    for (size_t i = 0; i < w->ns; ++i)
        if (w->s[i].alive) {
            tt_status st = smooth_segment(w, i);
            if (st != TT_OK)
                return st;
        }
    return TT_OK;
}

/* Whether ball (c, r) lies inside the round cone of slab a-b (smoothed
 * radii), within tol: distance to the axis at the nearest axis point plus r
 * at most the radius there. */
static int ball_in_slab(const double c[3], double r, const pt_ *a, const pt_ *b, double tol)
{
    double ab[3] = {b->c[0] - a->c[0], b->c[1] - a->c[1], b->c[2] - a->c[2]};
    double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2], t = 0;
    if (l2 > 0)
        t = ((c[0] - a->c[0]) * ab[0] + (c[1] - a->c[1]) * ab[1] + (c[2] - a->c[2]) * ab[2]) / l2;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double x[3] = {a->c[0] + t * ab[0], a->c[1] + t * ab[1], a->c[2] + t * ab[2]};
    return tt_dist3_(c, x) + SWALLOW_SHARE * r <= a->r + t * (b->r - a->r) + tol;
}

static void seg_box(work_ *w, size_t i)
{
    seg_ *s = &w->s[i];
    for (int a = 0; a < 3; ++a) {
        s->lo[a] = INFINITY;
        s->hi[a] = -INFINITY;
    }
    for (size_t k = 0; k <= s->n; ++k) {
        const pt_ *p = k < s->n ? &s->p[k]
                                : s->parent >= 0 ? &w->s[s->parent].p[w->s[s->parent].n - 1] : NULL;
        if (!p)
            break;
        for (int a = 0; a < 3; ++a) {
            s->lo[a] = fmin(s->lo[a], p->c[a] - p->r);
            s->hi[a] = fmax(s->hi[a], p->c[a] + p->r);
        }
    }
}

/* Whether ball (c, r) lies inside a round cone of a live segment that is not
 * marked (the segment under test, and its subtree); *held (may be NULL) =
 * the radius of the axis point that holds it. */
static int ball_in_tree(const work_ *w, const double c[3], double r, double tol, double *held)
{
    for (size_t i = 0; i < w->ns; ++i) {
        const seg_ *s = &w->s[i];
        if (!s->alive || w->mark[i])
            continue;
        if (c[0] < s->lo[0] - tol || c[1] < s->lo[1] - tol || c[2] < s->lo[2] - tol ||
            c[0] > s->hi[0] + tol || c[1] > s->hi[1] + tol || c[2] > s->hi[2] + tol)
            continue;
        for (size_t k = s->parent >= 0 ? 0 : 1; k < s->n; ++k) {
            const pt_ *a = k ? &s->p[k - 1] : &w->s[s->parent].p[w->s[s->parent].n - 1];
            if (ball_in_slab(c, r, a, &s->p[k], tol)) {
                if (held)
                    *held = fmax(a->r, s->p[k].r);
                return 1;
            }
        }
    }
    return 0;
}

/* The mean radius of a segment's own sections: the thinner of two channels
 * is tested first. */
static double seg_width(const work_ *w, size_t i)
{
    const seg_ *s = &w->s[i];
    double v = 0;
    for (size_t k = 0; k < s->n; ++k)
        v += s->p[k].r;
    return v / (double)s->n;
}

typedef struct leaf_ {
    double width;
    size_t seg;
} leaf_;

static int cmp_leaf(const void *x, const void *y)
{
    const leaf_ *a = x, *b = y;
    if (a->width != b->width)
        return a->width < b->width ? -1 : 1;
    return (a->seg > b->seg) - (a->seg < b->seg);
}

/* Room for `need` segments in every per-segment array. */
static tt_status grow(work_ *w, size_t need)
{
    if (need <= w->cap)
        return TT_OK;
    size_t cap = 2 * need + 8;
    seg_ *s = tt_realloc(w->ctx, w->s, cap * sizeof *s);
    if (s)
        w->s = s;
    int32_t *a = tt_realloc(w->ctx, w->nchild, cap * sizeof *a);
    if (a)
        w->nchild = a;
    int32_t *b = tt_realloc(w->ctx, w->cont, cap * sizeof *b);
    if (b)
        w->cont = b;
    uint8_t *m = tt_realloc(w->ctx, w->mark, cap);
    if (m)
        w->mark = m;
    leaf_ *l = tt_realloc(w->ctx, w->leaves, cap * sizeof *l);
    if (l)
        w->leaves = l;
    if (!s || !a || !b || !m || !l)
        return tt_error(w->ctx, TT_ERR_NOMEM, "tree cleaning: out of memory for %zu segments", cap);
    w->cap = cap;
    return chain_room(w, cap);
}

/* Mark segment i and its subtree (mark[] is cleared first). */
static void mark_subtree(work_ *w, size_t i)
{
    memset(w->mark, 0, w->ns);
    for (size_t j = 0; j < w->ns; ++j) {
        if (!w->s[j].alive)
            continue;
        int32_t u = (int32_t)j;
        while (u >= 0 && (size_t)u != i)
            u = w->s[u].parent;
        w->mark[j] = u >= 0;
    }
}

/* Split segment t after its section k (k + 1 < n): its tail becomes a new
 * child segment of t holding t's children. */
static tt_status split(work_ *w, size_t t, size_t k)
{
    tt_status st = grow(w, w->ns + 1);
    if (st != TT_OK)
        return st;
    seg_ *a = &w->s[t], *b = &w->s[w->ns];
    memset(b, 0, sizeof *b);
    b->n = b->cap = a->n - k - 1;
    b->p = tt_alloc(w->ctx, b->cap * sizeof *b->p);
    if (!b->p)
        return tt_error(w->ctx, TT_ERR_NOMEM, "tree cleaning: out of memory");
    memcpy(b->p, a->p + k + 1, b->n * sizeof *b->p);
    a->n = k + 1;
    b->alive = 1;
    b->parent = (int32_t)t;
    for (size_t j = 0; j < w->ns; ++j)
        if (w->s[j].alive && w->s[j].parent == (int32_t)t)
            w->s[j].parent = (int32_t)w->ns;
    w->mark[w->ns] = 0;
    w->ns++;
    seg_box(w, w->ns - 1);
    seg_box(w, t);
    return TT_OK;
}

/* The children of inner segment i (a channel inside a wider tube, which
 * goes) leave the tree where they leave its tubes: each drops its sections
 * inside the unmarked tree and starts at the unmarked section nearest to
 * its first section outside, which becomes a joint (split there). */
static tt_status reattach_children(work_ *w, size_t i)
{
    for (size_t j = 0; j < w->ns; ++j) {
        seg_ *c = &w->s[j];
        if (!c->alive || c->parent != (int32_t)i)
            continue;
        size_t e = 0;
        while (e + 1 < c->n && ball_in_tree(w, c->p[e].c, 0.0, 0.5 * w->hmin, NULL))
            ++e;
        double best = INFINITY;
        size_t bt = SIZE_MAX, bk = 0;
        for (size_t t = 0; t < w->ns; ++t) {
            const seg_ *s = &w->s[t];
            if (!s->alive || w->mark[t])
                continue;
            for (size_t k = s->parent < 0 ? 1 : 0; k < s->n; ++k) {
                double d = tt_dist3_(c->p[e].c, s->p[k].c);
                if (d < best) {
                    best = d;
                    bt = t;
                    bk = k;
                }
            }
        }
        if (bt == SIZE_MAX)
            continue;
        if (bk + 1 < w->s[bt].n) {
            tt_status st = split(w, bt, bk);
            if (st != TT_OK)
                return st;
            c = &w->s[j];
        }
        if (e > 0) {
            memmove(c->p, c->p + e, (c->n - e) * sizeof *c->p);
            c->n -= e;
        }
        c->parent = (int32_t)bt;
        seg_box(w, j);
    }
    return TT_OK;
}

/* Segments lying inside the rest of the tree go, the thinnest first (of two
 * channels inside each other the wider stays).  A leaf goes with its tube;
 * an inner segment only when the tubes that hold it are much wider (a
 * dissection's thin channel inside the aorta's outer wall, not a piece of a
 * trunk between its neighbours), and hands its children on to the tree
 * where they leave it. */
static tt_status prune_swallowed(work_ *w, size_t *pruned)
{
    tt_clean_count_children_(w);
    size_t nl = 0;
    for (size_t i = 0; i < w->ns; ++i) {
        seg_box(w, i);
        if (w->s[i].alive && w->s[i].parent >= 0) {
            w->leaves[nl].seg = i;
            w->leaves[nl++].width = seg_width(w, i);
        }
    }
    qsort(w->leaves, nl, sizeof *w->leaves, cmp_leaf);
    for (size_t q = 0; q < nl; ++q) {
        size_t i = w->leaves[q].seg;
        seg_ *s = &w->s[i];
        if (!s->alive)
            continue;
        int inner = w->nchild[i] > 0;
        if (inner) {
            mark_subtree(w, i);
        } else {
            memset(w->mark, 0, w->ns);
            w->mark[i] = 1;
        }
        size_t in = 0;
        for (size_t k = 0; k < s->n; ++k) {
            double held = 0;
            in += (size_t)(ball_in_tree(w, s->p[k].c, s->p[k].r, 0.5 * w->hmin + 0.1 * s->p[k].r,
                                        &held) &&
                           (!inner || held >= INNER_WIDER * s->p[k].r));
        }
        if (5 * in < 4 * s->n)
            continue;
        if (inner) {
            tt_status st = reattach_children(w, i);
            if (st != TT_OK)
                return st;
            s = &w->s[i];
        }
        s->alive = 0;
        (*pruned)++;
        tt_clean_count_children_(w);
    }
    return TT_OK;
}

/* Segments in parent-before-child order (roots first): order[0..count). */
tt_status tt_tree_clean_(tt_context *ctx, const tt_tree *in, double hmin, tt_tree *out,
                         tt_clean_stats_ *stats)
{
    memset(stats, 0, sizeof *stats);
    work_ w;
    memset(&w, 0, sizeof w);
    w.ctx = ctx;
    w.hmin = hmin;
    const size_t n0 = tt_tree_segment_count(in);
    if (n0 == 0)
        return TT_OK;
    const tt_segment *sg = tt_tree_segments(in);
    const tt_section *sc = tt_tree_sections(in);
    tt_status st = TT_OK;
    int32_t *map = NULL;
    size_t *order = NULL;
    tt_section *sec = NULL;
    if ((st = grow(&w, n0)) != TT_OK)
        goto done;
    for (size_t i = 0; i < n0; ++i) {
        seg_ *s = &w.s[i];
        memset(s, 0, sizeof *s);
        w.ns++;
        size_t k0 = sg[i].parent >= 0 ? 1 : 0;
        s->parent = sg[i].parent;
        s->alive = 1;
        s->n = s->cap = sg[i].count - k0;
        s->p = tt_alloc(ctx, s->cap * sizeof *s->p);
        if (!s->p) {
            st = tt_error(ctx, TT_ERR_NOMEM, "tree cleaning: out of memory");
            goto done;
        }
        for (size_t k = 0; k < s->n; ++k) {
            const tt_section *x = sc + sg[i].first + k0 + k;
            memcpy(s->p[k].c, x->c, sizeof x->c);
            s->p[k].raw = s->p[k].r = x->r;
        }
    }
    for (int round = 0; round < 64; ++round) {
        size_t joined = 0, pruned = 0;
        if ((st = join_chains(&w, &joined)) != TT_OK)
            goto done;
        size_t trimmed = trim_ends(&w);
        if ((st = tt_clean_own_roots_(&w, &stats->roots_remeasured)) != TT_OK)
            goto done;
        if ((st = smooth_radii(&w)) != TT_OK || (st = prune_swallowed(&w, &pruned)) != TT_OK)
            goto done;
        stats->chains_joined += joined;
        stats->sections_trimmed += trimmed;
        stats->leaves_swallowed += pruned;
        if (!joined && !trimmed && !pruned)
            break;
    }
    if ((st = join_chains(&w, &stats->chains_joined)) != TT_OK || (st = smooth_radii(&w)) != TT_OK)
        goto done;
    size_t maxn = 1;
    for (size_t i = 0; i < w.ns; ++i)
        if (w.s[i].alive && w.s[i].n > maxn)
            maxn = w.s[i].n;
    sec = tt_alloc(ctx, maxn * sizeof *sec);
    map = tt_alloc(ctx, w.ns * sizeof *map);
    order = tt_alloc(ctx, w.ns * sizeof *order);
    if (!sec || !map || !order) {
        st = tt_error(ctx, TT_ERR_NOMEM, "tree cleaning: out of memory");
        goto done;
    }
    for (size_t i = 0; i < w.ns; ++i)
        map[i] = -1;
    size_t no = tt_clean_tree_order_(&w, order);
    for (size_t q = 0; q < no; ++q) {
        size_t i = order[q];
        const seg_ *s = &w.s[i];
        if ((s->parent >= 0 && map[s->parent] < 0) || s->n < (s->parent < 0 ? 2u : 1u))
            continue;
        for (size_t k = 0; k < s->n; ++k) {
            memcpy(sec[k].c, s->p[k].c, sizeof sec[k].c);
            sec[k].r = s->p[k].r;
            if (s->p[k].r != s->p[k].raw)
                stats->radii_changed++;
        }
        st = tt_tree_add_segment(ctx, out, s->parent >= 0 ? map[s->parent] : -1, s->n, sec,
                                 &map[i]);
        if (st != TT_OK)
            goto done;
    }
done:
    if (w.s)
        for (size_t i = 0; i < w.ns; ++i)
            tt_free(ctx, w.s[i].p);
    tt_free(ctx, w.s);
    tt_free(ctx, w.nchild);
    tt_free(ctx, w.cont);
    tt_free(ctx, w.leaves);
    tt_free(ctx, w.mark);
    tt_free(ctx, w.chain);
    tt_free(ctx, w.arc);
    tt_free(ctx, w.buf);
    tt_free(ctx, map);
    tt_free(ctx, order);
    tt_free(ctx, sec);
    return st;
}
