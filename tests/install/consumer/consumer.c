/* A user's program: the example tree -> tiled with caps -> subdivided once ->
 * checked.  Prints the counts; exit 0 only for a closed surface. */
#include <tubetree/tubetree.h>

#include <stdio.h>

int main(void)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *tree = NULL;
    tt_mesh base, surf;
    tt_mesh_init(&base);
    tt_mesh_init(&surf);
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.caps = 1;
    to.ring_scale = tt_ring_scale_for_limit();
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 1;
    tt_mesh_report rep;
    tt_status st;
    if ((st = tt_tree_example(ctx, &tree)) || (st = tt_tile(ctx, tree, &to, &base, NULL)) ||
        (st = tt_subdivide(ctx, &base, tree, &so, &surf, NULL)) ||
        (st = tt_mesh_check(ctx, &surf, NULL, &rep))) {
        fprintf(stderr, "consumer: %s (%s)\n", tt_context_message(ctx), tt_status_name(st));
        return 1;
    }
    printf("tubetree %s: %zu segments, %zu base quads, %zu quads, euler %ld, closed %d\n",
           TT_VERSION_STRING, tt_tree_segment_count(tree), base.face_count, surf.face_count,
           rep.euler, rep.closed);
    int ok = rep.closed && surf.face_count == 4 * base.face_count;
    tt_mesh_free(&surf);
    tt_mesh_free(&base);
    tt_tree_destroy(tree);
    tt_context_destroy(ctx);
    return ok ? 0 : 1;
}
