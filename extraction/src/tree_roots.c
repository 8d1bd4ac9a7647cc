/* tt_tree_clean_'s branch roots (tree_clean_internal.h): where a side
 * branch leaves a wider vessel its first cross-sections lie inside the
 * parent, their rays crossed the parent's lumen and their radius is the
 * parent's (a 3-6 mm supra-aortic branch reads 11-15 mm at the aorta).  At
 * each joint, parents first, the child widest where it leaves the
 * ancestors' tubes goes on and keeps its radii; each side branch's sections
 * before it leaves the tubes take its own radius, measured there.
 * Iterative, no recursion. */
#include "tree_clean_internal.h"

#include <stdlib.h>
#include <string.h>

/* A child's root section measured the tube that holds it when its radius
 * is at most this much wider than that tube's there; a much wider one saw
 * something else (on the chest CTA the outer wall around a dissection's
 * lumen channel: 15-17 mm sections off 2.4-8 mm lumen joints). */
#define HOLD_SAME 1.25

/* A child is a branch whose root measured its parent only when its
 * radius from where it leaves on stays below this share of the tube
 * holding its first section (the 90th percentile of up to OWN_SECTIONS):
 * a wider one is the vessel going on.  The chest CTA's arch, 12 mm where
 * it leaves the ascending aorta's 14.6, keeps its 14-17 mm root sections;
 * the dissected descending aorta, its outer wall found on some sections
 * and not on the next, goes on from a 16.7 mm joint with a 6.3 mm lumen
 * median but 15 mm outer-wall sections among them (remeasured on its
 * median, the mid descending aorta fell from 26 to 12.6 mm). */
#define WIDE_SHARE 0.6

/* ... and its first section is at least this share of that tube (it
 * measured the parent: the chest CTA's branches start at 11-15 mm off a
 * 14.8 mm aorta).  Without it the phantoms' thin branches, whose roots
 * read thinner than their parents already, were remeasured too (median
 * radius error of the anisotropic phantom 9.5 -> 10.3 %). */
#define ROOT_SHARE 0.7

/* A section has left the holding tubes when its centre lies this share of
 * its radius outside them.  1 (its whole ball) kept the left carotid's
 * root on the chest CTA at 12.7 mm; 0 (its centre) took branches' radii
 * in their mouths (chest seeded surface Dice 0.54 instead of 0.68). */
#define CLEAR_SHARE 0.5

/* ... and when it leaves the tubes within this many of their radii of arc
 * length from the joint: a side branch leaves its parent within about a
 * parent radius plus its own, a channel along the parent (the dissected
 * descending aorta's two tracks, as wide as each other) runs on inside it
 * and is left to the pruning of leaves inside other tubes. */
#define LEAVES_WITHIN 2.0

/* How many sections (at most) from where a branch leaves tell how wide it
 * stays (WIDE_SHARE).  Its own radius is taken on the first 3: the median
 * of all of them put the phantoms' tapering branches thinner (anisotropic
 * phantom median radius error 10.3 %). */
#define OWN_SECTIONS 64

size_t tt_clean_tree_order_(work_ *w, size_t *order)
{
    size_t n = 0;
    for (size_t i = 0; i < w->ns; ++i)
        if (w->s[i].alive && w->s[i].parent < 0)
            order[n++] = i;
    for (size_t h = 0; h < n; ++h)
        for (size_t j = 0; j < w->ns; ++j)
            if (w->s[j].alive && w->s[j].parent == (int32_t)order[h])
                order[n++] = j;
    return n;
}

/* The holding tubes of a joint: polylines of sections (tracked radii). */
typedef struct hold_ {
    pt_ *p;
    size_t n, cap;
} hold_;

static tt_status hold_push(work_ *w, hold_ *h, const pt_ *q)
{
    if (h->n == h->cap) {
        size_t cap = 2 * h->cap + 16;
        pt_ *p = tt_realloc(w->ctx, h->p, cap * sizeof *p);
        if (!p)
            return tt_error(w->ctx, TT_ERR_NOMEM, "extract: out of memory");
        h->p = p;
        h->cap = cap;
    }
    h->p[h->n++] = *q;
    return TT_OK;
}

/* Whether a polyline walked this far (len mm, widest radius rmax) reaches
 * beyond where a child's roots can lie inside it. */
static int hold_done(const work_ *w, double len, double rmax)
{
    return len > 3.0 * rmax + 2.0 * w->hmin;
}

/* The ancestors' sections backwards from segment p's last (the joint). */
static tt_status hold_ancestors(work_ *w, int32_t p, hold_ *h)
{
    double len = 0, rmax = 0;
    h->n = 0;
    for (; p >= 0; p = w->s[p].parent)
        for (size_t k = w->s[p].n; k-- > 0;) {
            const pt_ *q = &w->s[p].p[k];
            if (h->n)
                len += tt_dist3_(h->p[h->n - 1].c, q->c);
            rmax = fmax(rmax, q->raw);
            tt_status st = hold_push(w, h, q);
            if (st != TT_OK || hold_done(w, len, rmax))
                return st;
        }
    return TT_OK;
}

/* The joint (segment p's last section) and child c's sections on. */
static tt_status hold_child(work_ *w, int32_t p, size_t c, hold_ *h)
{
    double len = 0, rmax = 0;
    h->n = 0;
    tt_status st = hold_push(w, h, &w->s[p].p[w->s[p].n - 1]);
    for (size_t k = 0; st == TT_OK && k < w->s[c].n; ++k) {
        const pt_ *q = &w->s[c].p[k];
        len += tt_dist3_(h->p[h->n - 1].c, q->c);
        rmax = fmax(rmax, q->raw);
        st = hold_push(w, h, q);
        if (hold_done(w, len, rmax))
            break;
    }
    return st;
}

/* How far point c lies outside the round cones of polyline h (tracked
 * radii; negative inside; +inf for no polyline); *r (may be NULL) = the
 * radius of the cone there when it is nearer than *r's cone was. */
static double clearance(const hold_ *h, const double c[3], double *best_cl, double *r)
{
    double best = INFINITY, br = 0;
    if (h->n == 1) {
        best = tt_dist3_(c, h->p[0].c) - h->p[0].raw;
        br = h->p[0].raw;
    }
    for (size_t k = 0; k + 1 < h->n; ++k) {
        const pt_ *a = &h->p[k], *b = &h->p[k + 1];
        double ab[3] = {b->c[0] - a->c[0], b->c[1] - a->c[1], b->c[2] - a->c[2]};
        double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2], t = 0;
        if (l2 > 0)
            t = ((c[0] - a->c[0]) * ab[0] + (c[1] - a->c[1]) * ab[1] +
                 (c[2] - a->c[2]) * ab[2]) / l2;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double x[3] = {a->c[0] + t * ab[0], a->c[1] + t * ab[1], a->c[2] + t * ab[2]};
        double rx = a->raw + t * (b->raw - a->raw);
        if (tt_dist3_(c, x) - rx < best) {
            best = tt_dist3_(c, x) - rx;
            br = rx;
        }
    }
    if (best_cl && best < *best_cl) {
        *best_cl = best;
        *r = br;
    }
    return best;
}

/* How far c lies outside the holding tubes a and b, and the radius of the
 * nearer one there. */
static double clearance2(const hold_ *a, const hold_ *b, const double c[3], double *r)
{
    double cl = INFINITY;
    *r = 0;
    clearance(a, c, &cl, r);
    clearance(b, c, &cl, r);
    return cl;
}

/* Segment j's first section that has left the holding tubes (CLEAR_SHARE)
 * (its count when none), its own radius *own: the median tracked radius of
 * up to 3 sections from the first clear one, and *wide: the 90th
 * percentile of up to OWN_SECTIONS from there to the end of its segment, looked for on along the
 * widest children while none is (from the last 3 of a leaf when none is
 * clear); *arc = the arc length from the joint to it (infinite when none
 * is: a spur or a channel inside, left to prune_swallowed). */
static size_t clear_from(const work_ *w, size_t j, const hold_ *a, const hold_ *b, double *own,
                         double *wide, double *arc)
{
    size_t e0 = SIZE_MAX;
    const double *prev = w->s[w->s[j].parent].p[w->s[w->s[j].parent].n - 1].c;
    *arc = 0;
    for (;;) {
        const seg_ *s = &w->s[j];
        size_t e = 0;
        double r;
        for (; e < s->n; prev = s->p[e++].c) {
            *arc += tt_dist3_(prev, s->p[e].c);
            if (clearance2(a, b, s->p[e].c, &r) >= CLEAR_SHARE * s->p[e].raw)
                break;
        }
        if (e0 == SIZE_MAX)
            e0 = e;
        size_t next = SIZE_MAX;
        double best = -1;
        for (size_t c = 0; e == s->n && c < w->ns; ++c)
            if (w->s[c].alive && w->s[c].parent == (int32_t)j && tt_clean_radius_from_(&w->s[c], 0) > best) {
                best = tt_clean_radius_from_(&w->s[c], 0);
                next = c;
            }
        if (next == SIZE_MAX) {
            size_t k0 = e < s->n ? e : s->n > 3 ? s->n - 3 : 0, m = 0;
            double v[OWN_SECTIONS];
            for (size_t k = k0; k < s->n && m < OWN_SECTIONS; ++k)
                v[m++] = s->p[k].raw;
            *own = tt_clean_radius_from_(s, k0);
            qsort(v, m, sizeof *v, tt_cmp_double_);
            *wide = m ? v[m - 1 - m / 10] : 0;
            if (e == s->n)
                *arc = INFINITY;
            return e0;
        }
        j = next;
    }
}

/* Child j held by the ancestors' tubes a and a sibling's b, when its first
 * section lies inside the ancestors' tubes with nearly their radius there
 * (ROOT_SHARE), its radius from there on stays below WIDE_SHARE of it (a
 * branch, not the vessel going on) and it
 * leaves the tubes within LEAVES_WITHIN of those radii (a branch leaves;
 * a duplicate channel runs on inside): its sections before the first clear
 * one that are wider than its own radius but not much wider than the tube
 * holding them take it. */
static void remeasure(work_ *w, size_t j, const hold_ *a, const hold_ *b, size_t *changed)
{
    seg_ *s = &w->s[j];
    double own, wide, arc, held = 0, cl = INFINITY;
    if (s->n == 0)
        return;
    size_t e = clear_from(w, j, a, b, &own, &wide, &arc);
    clearance(a, s->p[0].c, &cl, &held);
    if (!(cl < 0) || !(wide < WIDE_SHARE * held) ||
        !(s->p[0].raw >= ROOT_SHARE * held) || arc > LEAVES_WITHIN * held + 2.0 * w->hmin)
        return;
    for (size_t k = 0; k < e; ++k) {
        clearance2(a, b, s->p[k].c, &held);
        if (s->p[k].raw > own && s->p[k].raw <= HOLD_SAME * held) {
            s->p[k].raw = s->p[k].r = own;
            (*changed)++;
        }
    }
}

/* A child's first sections lie inside its parent's lumen: their rays cross
 * the parent and they measure it (on the chest CTA branches 3-6 mm wide
 * start at the ascending aorta's 12-15 mm).  Each child is measured where
 * it leaves the holding tubes (clear_from): the continuation (the
 * child widest where it leaves the ancestors' tubes, the joint's ball
 * included) is the vessel going on and keeps its radii; each side branch,
 * held by the ancestors' and the continuation's tubes, gives its sections
 * before that its own radius (remeasure).  Parents before children, so a
 * grandchild is held by the remeasured tubes.  *changed counts the
 * sections. */
tt_status tt_clean_own_roots_(work_ *w, size_t *changed)
{
    tt_status st = TT_OK;
    hold_ anc = {0}, cont = {0}, none = {0};
    size_t *order = tt_alloc(w->ctx, (w->ns + 1) * sizeof *order);
    if (!order)
        return tt_error(w->ctx, TT_ERR_NOMEM, "extract: out of memory");
    tt_clean_count_children_(w);
    size_t no = tt_clean_tree_order_(w, order);
    for (size_t q = 0; q < no; ++q) {
        int32_t p = (int32_t)order[q];
        if (w->nchild[p] == 0)
            continue;
        if ((st = hold_ancestors(w, p, &anc)) != TT_OK)
            break;
        size_t c = SIZE_MAX;
        double cown = -1;
        for (size_t j = 0; j < w->ns; ++j) {
            if (!w->s[j].alive || w->s[j].parent != p)
                continue;
            double own, wide, arc;
            clear_from(w, j, &anc, &none, &own, &wide, &arc);
            if (own > cown) {
                cown = own;
                c = j;
            }
        }
        if ((st = hold_child(w, p, c, &cont)) != TT_OK)
            break;
        for (size_t j = 0; j < w->ns; ++j)
            if (j != c && w->s[j].alive && w->s[j].parent == p)
                remeasure(w, j, &anc, &cont, changed);
    }
    tt_free(w->ctx, anc.p);
    tt_free(w->ctx, cont.p);
    tt_free(w->ctx, order);
    return st;
}
