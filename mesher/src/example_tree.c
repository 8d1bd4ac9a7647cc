/* A small liver-portal-like tree in LPS mm: the embedded default input
 * until the phantom exists.  The main portal vein (r 8 mm) rises from
 * inferior-medial to the hilum and splits into the right and left portal
 * veins; the right one trifurcates (anterior, posterior, a small caudate
 * branch), the left one trifurcates (segments II, III, IV); the anterior and
 * posterior branches bifurcate once more.  13 segments, radii 8 -> 1 mm,
 * every child forward of its joint (angles 20-70 degrees). */
#include "tubetree/mesher.h"

typedef struct piece {
    int parent; /* index into the table, -1 for the root */
    int n;      /* sections listed (after the joint for children) */
    tt_section s[5];
} piece;

static const piece pieces[] = {
    /* 0 main portal vein */
    {-1, 5, {{{-10, 20, -70}, 8.0}, {{-15, 18, -62}, 7.8}, {{-20, 16, -54}, 7.6},
             {{-26, 14, -46}, 7.5}, {{-32, 12, -38}, 7.5}}},
    /* 1 right portal vein */
    {0, 3, {{{-40, 12, -35}, 6.5}, {{-48, 12, -32}, 6.0}, {{-56, 12, -30}, 6.0}}},
    /* 2 left portal vein */
    {0, 3, {{{-26, 8, -30}, 5.5}, {{-18, 4, -24}, 5.0}, {{-10, 0, -20}, 5.0}}},
    /* 3 right anterior */
    {1, 3, {{{-62, 6, -24}, 3.5}, {{-68, 0, -16}, 3.0}, {{-72, -4, -6}, 2.5}}},
    /* 4 right posterior */
    {1, 3, {{{-64, 18, -28}, 3.5}, {{-72, 24, -26}, 3.0}, {{-80, 30, -24}, 2.5}}},
    /* 5 caudate branch (leaf) */
    {1, 3, {{{-60, 14, -22}, 2.0}, {{-62, 16, -12}, 1.5}, {{-63, 17, -4}, 1.2}}},
    /* 6 segment II (leaf) */
    {2, 3, {{{-4, -2, -14}, 2.5}, {{2, -4, -6}, 2.0}, {{6, -5, 2}, 1.5}}},
    /* 7 segment III (leaf) */
    {2, 3, {{{-2, -6, -20}, 2.5}, {{6, -12, -20}, 2.0}, {{12, -16, -18}, 1.5}}},
    /* 8 segment IV (leaf) */
    {2, 3, {{{-12, -6, -14}, 2.0}, {{-14, -12, -8}, 1.6}, {{-15, -16, 0}, 1.2}}},
    /* 9 segment VIII (leaf) */
    {3, 3, {{{-74, -8, 2}, 2.0}, {{-76, -10, 10}, 1.5}, {{-77, -11, 18}, 1.0}}},
    /* 10 segment V (leaf) */
    {3, 3, {{{-78, -4, -2}, 2.0}, {{-84, -4, 2}, 1.5}, {{-90, -4, 6}, 1.0}}},
    /* 11 segment VI (leaf) */
    {4, 3, {{{-86, 32, -30}, 2.0}, {{-92, 34, -36}, 1.5}, {{-96, 35, -42}, 1.0}}},
    /* 12 segment VII (leaf) */
    {4, 3, {{{-86, 34, -18}, 2.0}, {{-90, 38, -10}, 1.5}, {{-93, 40, -2}, 1.0}}},
};

tt_status tt_tree_example(tt_context *ctx, tt_tree **out)
{
    tt_tree *t;
    tt_status st = tt_tree_create(ctx, &t);
    if (st)
        return st;
    int32_t index[sizeof pieces / sizeof pieces[0]];
    for (size_t i = 0; i < sizeof pieces / sizeof pieces[0]; i++) {
        const piece *p = &pieces[i];
        int32_t parent = p->parent < 0 ? -1 : index[p->parent];
        if ((st = tt_tree_add_segment(ctx, t, parent, (size_t)p->n, p->s, &index[i]))) {
            tt_tree_destroy(t);
            *out = NULL;
            return st;
        }
    }
    *out = t;
    return TT_OK;
}
