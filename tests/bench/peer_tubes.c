/* peer_tubes: vtkTubeFilter per segment (generalized cylinders, open and
 * overlapping at every joint), as a peer of tubetree in run_peers.sh.
 *   peer_tubes TREE.swc SIDES OUT.ply
 * One polyline per tree segment (its joint section included), radius by the
 * sections' radii, SIDES sides, no caps; triangles. */
#include "bench_peer.h"

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: peer_tubes TREE.swc SIDES OUT.ply\n");
        return 1;
    }
    int sides = atoi(argv[2]);
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *tree;
    if (!ctx || tt_swc_read(ctx, argv[1], &tree))
        return peer_fail("peer_tubes", ctx);
    double t0 = peer_now();
    const tt_section *s = tt_tree_sections(tree);
    const tt_segment *g = tt_tree_segments(tree);
    size_t ns = tt_tree_section_count(tree), ng = tt_tree_segment_count(tree);
    size_t *off = malloc((ng + 1) * sizeof *off);
    double *xyz = malloc(3 * ns * sizeof *xyz), *r = malloc(ns * sizeof *r);
    if (!off || !xyz || !r)
        return 2;
    for (size_t k = 0; k <= ng; k++)
        off[k] = k < ng ? g[k].first : ns;
    for (size_t i = 0; i < ns; i++) {
        memcpy(xyz + 3 * i, s[i].c, sizeof s[i].c);
        r[i] = s[i].r;
    }
    peer_tris tris = {0, 0, NULL, NULL};
    if (peer_tubes(ng, off, xyz, r, sides, &tris)) {
        fprintf(stderr, "peer_tubes: vtkTubeFilter failed\n");
        return 2;
    }
    double t1 = peer_now();
    if (peer_write(ctx, &tris, NULL, NULL, argv[3], "peer_tubes: vtkTubeFilter per segment"))
        return peer_fail("peer_tubes", ctx);
    printf("sides=%d segments=%zu tube_s=%.3f triangles=%zu\n", sides, ng, t1 - t0, tris.ntris);
    free(off), free(xyz), free(r), free(tris.points), free(tris.tris);
    tt_tree_destroy(tree);
    tt_context_destroy(ctx);
    return 0;
}
