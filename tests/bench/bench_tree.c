/* bench_tree: the input trees of run_peers.sh, as SWC in mm.
 *   bench_tree random SLABS SEED OUT.swc   tt_tree_random, default options
 *   bench_tree convert IN.{vtp,tre,swc} SCALE OUT.swc
 *                                          read (VMTK .vtp: radius array found
 *                                          automatically), scale (cm -> mm: 10)
 *   bench_tree obj MESH.{ply,obj,vtp,vtk,stl} OUT.obj
 *                                          a mesh as OBJ (for tests/cgal/cgal_selfint)
 * Prints slabs, segments, r_min and r_max (obj: faces). */
#include "bench_peer.h"
#include "tubetree/modules.h"

#include <math.h>

int main(int argc, char **argv)
{
    if ((argc < 5 || (strcmp(argv[1], "random") && strcmp(argv[1], "convert"))) &&
        !(argc == 4 && !strcmp(argv[1], "obj"))) {
        fprintf(stderr, "usage: bench_tree random SLABS SEED OUT.swc | convert IN SCALE OUT.swc\n");
        return 1;
    }
    tt_context *ctx = tt_context_create(NULL);
    if (argc == 4 && !strcmp(argv[1], "obj")) {
        tt_mesh m;
        tt_mesh_init(&m);
        if (tt_import_mesh(ctx, argv[2], &m, NULL) || tt_mesh_write(ctx, &m, argv[3], NULL))
            return peer_fail("bench_tree", ctx);
        printf("faces=%zu\n", m.face_count);
        tt_mesh_free(&m);
        tt_context_destroy(ctx);
        return 0;
    }
    tt_tree *t = NULL;
    tt_status st;
    if (!strcmp(argv[1], "random")) {
        tt_random_tree_options o;
        tt_random_tree_options_default(&o);
        o.target_slabs = (size_t)atof(argv[2]);
        o.seed = strtoull(argv[3], NULL, 10);
        st = tt_tree_random(ctx, &o, &t);
    } else {
        const char *in = argv[2];
        size_t n = strlen(in);
        if (n > 4 && !strcmp(in + n - 4, ".vtp"))
            st = tt_vmtk_read(ctx, in, NULL, 0, &t);
        else if (n > 4 && !strcmp(in + n - 4, ".tre"))
            st = tt_tre_read(ctx, in, &t);
        else
            st = tt_swc_read(ctx, in, &t);
        if (!st)
            tt_tree_scale(t, atof(argv[3]));
    }
    if (!st)
        st = tt_swc_write(ctx, t, argv[4], "bench_tree: a run_peers.sh input; space LPS; units mm");
    if (st)
        return peer_fail("bench_tree", ctx);
    const tt_section *s = tt_tree_sections(t);
    double rmin = INFINITY, rmax = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); i++)
        rmin = fmin(rmin, s[i].r), rmax = fmax(rmax, s[i].r);
    printf("slabs=%zu segments=%zu r_min=%.4g r_max=%.4g\n", tt_tree_slab_count(t),
           tt_tree_segment_count(t), rmin, rmax);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
