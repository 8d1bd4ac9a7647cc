/* Where do prepared random trees still self-intersect at level 0?
 *
 * For seeded random trees (the family of the test
 * prepare_random_trees_fewer_self_intersections: 200 slabs, up to 6
 * children, branch angles up to 150 degrees, 25 degrees of bend per slab)
 * this tiles the raw and the prepared tree (default options: with
 * verification, what is left is mostly tube/tube crossings, which break the
 * preconditions), lists the intersecting face
 * pairs (selfint.h) and sorts each pair by the segments its faces come from
 * (mesh->face_segment).  A "joint face" uses a vertex that faces of another
 * segment use too (a hole, a child's first slab, a transition patch).
 *
 *   joint/joint parent-child, siblings, other: both faces at joints
 *   joint/tube: one face at a joint, the other an ordinary tube quad
 *               (split by whose tube: the joint face's own segment = its
 *               first slab folds against its next slab; its parent; a
 *               sibling, e.g. the straightest child's tube; other)
 *   tube/tube:  both ordinary quads of different segments: branches that
 *               cross away from joints (tt_tree_random does not avoid them)
 *   short:      pairs with a face on, or next to, a segment between two
 *               joints shorter than 2 (r0 + r1): joints closer than the
 *               clearance that preparation did not merge.
 *
 * usage: bench_selfint_causes [seeds (6)] [slabs (200)] */
#include "tubetree/mesher.h"
#include "../../mesher/src/selfint.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

enum { C_JJ_PC, C_JJ_SIB, C_JJ_OTHER, C_JT_SELF, C_JT_PARENT, C_JT_SIB, C_JT_OTHER, C_TT, C_SHORT,
       C_N };
static const char *const names[C_N] = {"jj-parent", "jj-sibling", "jj-other", "jt-own",
                                       "jt-parent", "jt-sibling", "jt-other", "tube-tube",
                                       "short"};

static int short_joint_segment(const tt_tree *t, int32_t g)
{
    const tt_segment *sg = tt_tree_segments(t);
    if (g < 0 || sg[g].parent < 0 || sg[g].first_child < 0)
        return 0;
    const tt_section *q = tt_tree_sections(t) + sg[g].first;
    double L = 0;
    for (uint32_t k = 0; k + 1 < sg[g].count; k++) {
        double e0 = q[k + 1].c[0] - q[k].c[0], e1 = q[k + 1].c[1] - q[k].c[1],
               e2 = q[k + 1].c[2] - q[k].c[2];
        L += sqrt(e0 * e0 + e1 * e1 + e2 * e2);
    }
    return L < 2 * (q[0].r + q[sg[g].count - 1].r);
}

static int classify(tt_context *ctx, const tt_tree *t, size_t *cat, size_t *total)
{
    tt_mesh m;
    tt_mesh_init(&m);
    tt_tile_options to;
    tt_tile_options_default(&to);
    if (tt_tile(ctx, t, &to, &m, NULL)) {
        fprintf(stderr, "tile: %s\n", tt_context_message(ctx));
        return 1;
    }
    size_t n = 0, maxp = 1u << 20;
    uint32_t *pairs = malloc(2 * maxp * sizeof *pairs);
    int32_t *vseg = malloc((m.point_count + 1) * sizeof *vseg);
    char *multi = calloc(m.point_count + 1, 1);
    if (!pairs || !vseg || !multi || !m.face_segment ||
        tt_mesh_self_intersection_pairs_(ctx, &m, &n, pairs, maxp)) {
        fprintf(stderr, "self-intersections: %s\n", tt_context_message(ctx));
        return 1;
    }
    for (size_t v = 0; v < m.point_count; v++)
        vseg[v] = -1;
    for (size_t f = 0; f < m.face_count; f++)
        for (unsigned k = 0; k < m.face_size; k++) {
            uint32_t v = m.faces[m.face_size * f + k];
            if (vseg[v] < 0) vseg[v] = m.face_segment[f];
            else if (vseg[v] != m.face_segment[f]) multi[v] = 1;
        }
    const tt_segment *sg = tt_tree_segments(t);
    for (size_t i = 0; i < n && i < maxp; i++) {
        uint32_t fa = pairs[2 * i], fb = pairs[2 * i + 1];
        int32_t a = m.face_segment[fa], b = m.face_segment[fb];
        int ja = 0, jb = 0;
        for (unsigned k = 0; k < m.face_size; k++) {
            ja |= multi[m.faces[m.face_size * fa + k]];
            jb |= multi[m.faces[m.face_size * fb + k]];
        }
        int c;
        if (ja && jb)
            c = (sg[a].parent == b || sg[b].parent == a) ? C_JJ_PC
                : (a != b && sg[a].parent == sg[b].parent) ? C_JJ_SIB : C_JJ_OTHER;
        else if (ja || jb) {
            int32_t j = ja ? a : b, o = ja ? b : a;
            c = j == o ? C_JT_SELF : sg[j].parent == o ? C_JT_PARENT
                : (sg[j].parent >= 0 && sg[j].parent == sg[o].parent) ? C_JT_SIB : C_JT_OTHER;
        } else
            c = C_TT;
        cat[c]++;
        if (short_joint_segment(t, a) || short_joint_segment(t, b) ||
            short_joint_segment(t, sg[a].parent) || short_joint_segment(t, sg[b].parent))
            cat[C_SHORT]++;
    }
    *total += n;
    free(pairs);
    free(vseg);
    free(multi);
    tt_mesh_free(&m);
    return 0;
}

int main(int argc, char **argv)
{
    int seeds = argc > 1 ? atoi(argv[1]) : 6;
    size_t slabs = argc > 2 ? (size_t)atol(argv[2]) : 200;
    tt_context *ctx = tt_context_create(NULL);
    size_t all[2][C_N] = {{0}}, tot[2] = {0, 0};
    printf("seed  raw  prepared |");
    for (int c = 0; c < C_N; c++)
        printf(" %s", names[c]);
    printf("   (prepared)\n");
    for (int s = 1; s <= seeds; s++) {
        tt_random_tree_options ro;
        tt_random_tree_options_default(&ro);
        ro.seed = (uint64_t)s;
        ro.target_slabs = slabs;
        ro.max_children = 6;
        ro.max_branch_angle_deg = 150;
        ro.curvature_deg = 25;
        tt_tree *t = NULL, *p = NULL;
        if (tt_tree_random(ctx, &ro, &t) || tt_prepare(ctx, t, NULL, &p, NULL)) {
            fprintf(stderr, "seed %d: %s\n", s, tt_context_message(ctx));
            return 1;
        }
        size_t cat[2][C_N] = {{0}}, n[2] = {0, 0};
        if (classify(ctx, t, cat[0], &n[0]) || classify(ctx, p, cat[1], &n[1]))
            return 1;
        printf("%4d %5zu %8zu |", s, n[0], n[1]);
        for (int c = 0; c < C_N; c++)
            printf(" %9zu", cat[1][c]);
        printf("\n");
        for (int k = 0; k < 2; k++) {
            tot[k] += n[k];
            for (int c = 0; c < C_N; c++)
                all[k][c] += cat[k][c];
        }
        tt_tree_destroy(t);
        tt_tree_destroy(p);
        tt_clear_warnings(ctx);
    }
    printf("all  %5zu %8zu |", tot[0], tot[1]);
    for (int c = 0; c < C_N; c++)
        printf(" %9zu", all[1][c]);
    printf("\n");
    tt_context_destroy(ctx);
    return 0;
}
