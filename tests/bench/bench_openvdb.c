/* bench_openvdb: tubetree level 3 against the sparse implicit route (the
 * exact round-cone union sampled in a narrow band on an OpenVDB grid,
 * meshed by volumeToMesh), in one process, on the same random trees.
 *
 *   bench_openvdb [SLABS ...]     (default: 100 1000 10000; env
 *                                  OPENVDB_MAX_VOXELS [4e8] skips steps
 *                                  whose band would take more evaluations)
 *
 * Trees: tt_tree_random, radii 0.3..5 mm, seed 1.  tubetree: prepare for
 * level 3 (verification of the plain level-3 surface), tile, subdivide with
 * the radius-exact fit (what `tubetree mesh --level 3` does before writing).
 * Distance both ways (twoway.h): surface samples -> mesh p95 of the radius
 * over all samples, and mesh vertices -> surface.  The figure matched is the
 * samples' p95 over the surface tubetree's mesh has (samples within 0.5 r of
 * it): where preparation dropped branches the all-samples p95 is that of
 * the missing surface (printed, with the share of such samples).
 * OpenVDB: the voxel step is searched (halved from r_min, then refined by
 * bisection) for the largest step whose samples -> mesh p95 is at most
 * tubetree's; its time is sampling + meshing at that step.  Prints time,
 * faces (triangles) and the ratios.  Targets (issue 15): tubetree >= 10x
 * faster with >= 10x fewer faces.  Figures only. */
#include "tubetree/modules.h"
#include "../../mesher/src/ideal_internal.h"
#include "peer_openvdb.h"
#include "twoway.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct slabs {
    const tt_section **a, **b;
    size_t n;
} slabs;

static double slab_dist(void *user, size_t i, const double p[3])
{
    const slabs *s = user;
    return tt_round_cone_distance_(s->a[i]->c, s->a[i]->r, s->b[i]->c, s->b[i]->r, p);
}

static int vdb_run(const tt_tree *t, slabs *sl, const double *boxes, double h, tt_context *ctx,
                   double *secs, size_t *tris, double *p95, double *area_vox)
{
    pvdb_mesh pm;
    char err[256] = "";
    if (pvdb_mesh_union(sl->n, boxes, slab_dist, sl, h, 3.0, &pm, err)) {
        printf("    OpenVDB step %.4f mm: %s\n", h, err);
        return -1;
    }
    tt_mesh m;
    tt_mesh_init(&m);
    int rc = -1;
    tw_figures f;
    if (!tt_mesh_reserve(ctx, &m, pm.npoints, pm.ntris, 3, 0, 0)) {
        memcpy(m.points, pm.points, 3 * pm.npoints * sizeof(double));
        memcpy(m.faces, pm.tris, 3 * pm.ntris * sizeof(uint32_t));
        m.point_count = pm.npoints;
        m.face_count = pm.ntris;
        if (!tw_measure(ctx, &m, t, 0.25, &f)) {
            *secs = pm.seconds_sample + pm.seconds_mesh;
            *tris = pm.ntris;
            *p95 = f.s_near_p95;
            *area_vox = (double)pm.active_voxels;
            printf("    OpenVDB step %.4f mm: %.2f s (sample %.2f, mesh %.2f), %zu active voxels, %zu "
                   "triangles, samples->mesh p95 %.3f %% (within 0.5 r %.3f; tube %.3f, joint %.3f), "
                   "vertices->union tube p95 %.3f %%\n",
                   h, *secs, pm.seconds_sample, pm.seconds_mesh, pm.active_voxels, pm.ntris,
                   f.s_all_p95, f.s_near_p95, f.s_tube_p95, f.s_joint_p95, f.v_tube_p95);
            fflush(stdout);
            rc = 0;
        }
    }
    tt_mesh_free(&m);
    pvdb_mesh_free(&pm);
    return rc;
}

static void run(tt_context *ctx, size_t S, double max_eval)
{
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = 1;
    ro.target_slabs = S;
    ro.min_radius = 0.3;
    ro.max_radius = 5;
    tt_tree *t = NULL, *p = NULL, *fit = NULL;
    if (tt_tree_random(ctx, &ro, &t)) {
        printf("random %zu: %s\n", S, tt_context_message(ctx));
        return;
    }
    /* tubetree */
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 3;
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = tt_ring_scale_for_limit();
    tt_mesh base, m;
    tt_mesh_init(&base);
    tt_mesh_init(&m);
    double t0 = tt_clock_seconds();
    tt_status st = tt_prepare_for_surface(ctx, t, NULL, &so, &p, &fit, NULL);
    double t1 = tt_clock_seconds();
    if (!st)
        st = tt_tile(ctx, p, &to, &base, NULL);
    if (!st)
        st = tt_subdivide(ctx, &base, fit, &so, &m, NULL);
    double t2 = tt_clock_seconds();
    tw_figures f;
    if (st || tw_measure(ctx, &m, t, 0.25, &f)) {
        printf("random %zu: tubetree failed: %s\n", S, tt_context_message(ctx));
        goto done;
    }
    const double tt_secs = t2 - t0;
    const size_t tt_tris = 2 * m.face_count;
    printf("random %zu slabs (r 0.3-5 mm): tubetree level 3 %.2f s (prepare %.2f, tile+subdivide+fit "
           "%.2f), %zu quads = %zu triangles, samples->mesh p95 %.3f %% (within 0.5 r %.3f; tube "
           "%.3f, joint %.3f; %zu of %zu samples farther than 0.5 r), vertices->union tube p95 "
           "%.3f %%\n",
           S, tt_secs, t1 - t0, t2 - t1, m.face_count, tt_tris, f.s_all_p95, f.s_near_p95,
           f.s_tube_p95, f.s_joint_p95, f.s_far, f.samples, f.v_tube_p95);
    fflush(stdout);
    /* OpenVDB: the slabs of the input (the union tubetree is measured against) */
    {
        const tt_segment *sg = tt_tree_segments(t);
        const tt_section *q = tt_tree_sections(t);
        size_t n = tt_tree_slab_count(t), k = 0;
        slabs sl = {malloc(n * sizeof *sl.a), malloc(n * sizeof *sl.b), n};
        double *boxes = malloc(6 * n * sizeof *boxes), rmin = INFINITY, vol = 0;
        if (!sl.a || !sl.b || !boxes)
            goto vdone;
        for (size_t s = 0; s < tt_tree_segment_count(t); s++)
            for (uint32_t i = 0; i + 1 < sg[s].count && k < n; i++, k++) {
                const tt_section *A = q + sg[s].first + i, *B = A + 1;
                sl.a[k] = A, sl.b[k] = B;
                double *b = boxes + 6 * k, e = 1;
                for (int c = 0; c < 3; c++) {
                    b[c] = fmin(A->c[c] - A->r, B->c[c] - B->r);
                    b[3 + c] = fmax(A->c[c] + A->r, B->c[c] + B->r);
                    e *= b[3 + c] - b[c];
                }
                vol += e;
                rmin = fmin(rmin, fmin(A->r, B->r));
            }
        sl.n = k;
        /* the largest step with p95 <= tubetree's: from r_min / 2 halving
         * until it is met, then 3 bisection steps between the last two */
        double good = 0, bad = 0, gs = 0, ga = 0;
        size_t gt = 0;
        for (double h = rmin / 2; h > rmin / 64; h /= 2) {
            double eval = vol / (h * h * h); /* voxels of the boxes, band included roughly */
            if (eval > max_eval) {
                printf("    OpenVDB step %.4f mm: skipped (~%.2g voxel evaluations > %.2g)\n", h, eval,
                       max_eval);
                break;
            }
            double secs, p95, av;
            size_t tris;
            if (vdb_run(t, &sl, boxes, h, ctx, &secs, &tris, &p95, &av))
                break;
            if (p95 <= f.s_near_p95) {
                good = h, gs = secs, gt = tris, ga = av;
                break;
            }
            bad = h;
        }
        for (int it = 0; it < 3 && good > 0 && bad > 0; it++) {
            double h = 0.5 * (good + bad), secs, p95, av;
            size_t tris;
            if (vdb_run(t, &sl, boxes, h, ctx, &secs, &tris, &p95, &av))
                break;
            if (p95 <= f.s_near_p95)
                good = h, gs = secs, gt = tris, ga = av;
            else
                bad = h;
        }
        if (good > 0)
            printf("random %zu: OpenVDB at step %.4f mm (p95 <= tubetree's %.3f %%): %.2f s, %zu "
                   "triangles, %.0f active voxels; tubetree %.2fx faster, %.2fx fewer triangles "
                   "(targets >= 10x, >= 10x)\n",
                   S, good, f.s_near_p95, gs, gt, ga, gs / tt_secs, (double)gt / (double)tt_tris);
        else
            printf("random %zu: OpenVDB reached no step with p95 <= tubetree's %.3f %% within the "
                   "limits\n", S, f.s_near_p95);
    vdone:
        free(sl.a);
        free(sl.b);
        free(boxes);
    }
done:
    fflush(stdout);
    tt_clear_warnings(ctx);
    tt_mesh_free(&base);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_tree_destroy(p);
    tt_tree_destroy(fit);
}

int main(int argc, char **argv)
{
    tt_context *ctx = tt_context_create(NULL);
    double max_eval = getenv("OPENVDB_MAX_VOXELS") ? atof(getenv("OPENVDB_MAX_VOXELS")) : 4e8;
    if (argc < 2) {
        run(ctx, 100, max_eval);
        run(ctx, 1000, max_eval);
        run(ctx, 10000, max_eval);
    }
    for (int i = 1; i < argc; i++)
        run(ctx, (size_t)atof(argv[i]), max_eval);
    tt_context_destroy(ctx);
    return 0;
}
