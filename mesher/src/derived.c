/* Derived data of the tiling (paper §2.2): directions, normals, the average
 * joint normal, forward/backward classification, the straightest child.
 *
 * Degenerate input (never NaN): a zero-length slab reuses the previous slab's
 * direction (the first slab of a segment takes the next non-degenerate one);
 * a segment whose slabs are all degenerate takes its incoming direction; a
 * 180-degree turn, where dir_{i-1} + dir_i vanishes, uses dir_i. */
#include "derived.h"

#include "tree_internal.h"
#include "vec3.h"

void tt_segment_first_dir_(const tt_section *sec, const tt_segment *g, const double fallback[3],
                           double out[3])
{
    const tt_section *s = sec + g->first;
    for (uint32_t i = 0; i + 1 < g->count; i++)
        if (tt_slab_dir_(&s[i], &s[i + 1], out))
            return;
    v3_copy(fallback, out);
}

size_t tt_child_count_(const tt_tree *t, int32_t s)
{
    size_t n = 0;
    for (int32_t c = t->seg[s].first_child; c >= 0; c = t->seg[c].next_sibling)
        n++;
    return n;
}

void tt_joint_navg_(const tt_tree *t, int32_t s, const double n_in[3], double n_avg[3])
{
    double sum[3];
    v3_copy(n_in, sum);
    for (int32_t c = t->seg[s].first_child; c >= 0; c = t->seg[c].next_sibling) {
        double d[3];
        tt_segment_first_dir_(t->sec, &t->seg[c], n_in, d);
        if (v3_dot(d, n_in) > 0)
            v3_add(sum, d, sum);
    }
    /* |sum| >= 1: n_in plus vectors with a positive component along n_in */
    if (!v3_normalize_if(sum, 1e-20))
        v3_copy(n_in, sum);
    v3_copy(sum, n_avg);
}

int tt_joint_classify_(const tt_tree *t, int32_t s, const double n_in[3], tt_straightest crit,
                       const uint64_t *subtree, tt_child_ *kids, size_t cap, tt_joint_ *out)
{
    size_t n = 0;
    double sum[3];
    v3_copy(n_in, sum);
    v3_copy(n_in, out->n_in);
    for (int32_t c = t->seg[s].first_child; c >= 0; c = t->seg[c].next_sibling, n++) {
        if (n == cap)
            return 0;
        tt_child_ *k = &kids[n];
        k->seg = c;
        tt_segment_first_dir_(t->sec, &t->seg[c], n_in, k->dir0);
        k->positive = v3_dot(k->dir0, n_in) > 0;
        if (k->positive)
            v3_add(sum, k->dir0, sum);
    }
    if (!v3_normalize_if(sum, 1e-20))
        v3_copy(n_in, sum);
    v3_copy(sum, out->n_avg);
    out->count = n;
    out->forward = out->backward = 0;
    out->straightest = -1;
    double best_dot = -2.0, best_key = 0;
    for (size_t i = 0; i < n; i++) {
        tt_child_ *k = &kids[i];
        double d = v3_dot(k->dir0, out->n_avg);
        k->forward = d > 0;
        if (!k->forward) {
            out->backward++;
            continue;
        }
        out->forward++;
        /* criterion key (larger wins); ties fall back to the direction */
        double key = 0;
        if (crit == TT_STRAIGHTEST_DIAMETER) {
            const tt_segment *g = &t->seg[k->seg];
            key = t->sec[g->first + 1].r;
        } else if (crit == TT_STRAIGHTEST_SUBTREE && subtree) {
            key = (double)subtree[k->seg];
        }
        if (out->straightest < 0 || key > best_key || (key == best_key && d > best_dot + TT_STRAIGHTEST_TIE)) {
            out->straightest = (long)i;
            best_key = key;
            best_dot = d;
        }
    }
    return 1;
}

void tt_subtree_sections_(const tt_tree *t, uint64_t *subtree)
{
    for (size_t i = 0; i < t->nseg; i++)
        subtree[i] = t->seg[i].count;
    for (size_t i = t->nseg; i-- > 0;)
        if (t->seg[i].parent >= 0)
            subtree[t->seg[i].parent] += subtree[i];
}
