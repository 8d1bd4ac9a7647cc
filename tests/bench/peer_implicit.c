/* peer_implicit: the implicit route (what VMTK's centerline modeller followed
 * by marching cubes does), as a peer of tubetree in run_peers.sh.
 *   peer_implicit TREE.swc DIVISOR OUT.ply [MAX_VOXELS=3e8]
 * Grid step h = r_min / DIVISOR over the tree's bounding box; each round cone
 * (a slab: spheres at both sections, swept) writes its exact signed distance
 * (Quilez's round-cone formula) into the voxels of its own box (+2h), the
 * grid keeps the minimum (the union; outside every box +2h); then
 * vtkFlyingEdges3D at 0 (peer_vtk.cxx).  Prints one line of key=value
 * figures; exit 3 (with "skipped: ...") when the grid exceeds MAX_VOXELS.
 * VERIFY (5th argument "verify"): also compare every 101st voxel within 2h of
 * the surface with tt_ideal_distance (the exact union): signs must agree, and
 * outside the tubes the values too (inside, a minimum of cone distances is
 * not the union's distance, only its sign); prints the mismatches. */
#include "bench_peer.h"

#include <math.h>

/* Signed distance from p to the round cone of spheres (a, ra) and (b, rb). */
static double round_cone(const double p[3], const double a[3], double ra, const double b[3],
                         double rb)
{
    double ba[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double pa[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double l2 = ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2];
    double rr = ra - rb;
    if (l2 <= rr * rr) { /* one sphere holds the other */
        const double *c = ra >= rb ? a : b;
        double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - (ra >= rb ? ra : rb);
    }
    double a2 = l2 - rr * rr, il2 = 1.0 / l2;
    double y = pa[0] * ba[0] + pa[1] * ba[1] + pa[2] * ba[2], z = y - l2;
    double w[3] = {pa[0] * l2 - ba[0] * y, pa[1] * l2 - ba[1] * y, pa[2] * l2 - ba[2] * y};
    double x2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    double y2 = y * y * l2, z2 = z * z * l2;
    double k = (rr > 0 ? 1 : rr < 0 ? -1 : 0) * rr * rr * x2;
    if ((z > 0 ? 1 : z < 0 ? -1 : 0) * a2 * z2 > k)
        return sqrt(x2 + z2) * il2 - rb;
    if ((y > 0 ? 1 : y < 0 ? -1 : 0) * a2 * y2 < k)
        return sqrt(x2 + y2) * il2 - ra;
    return (sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
}

static size_t clampi(double v, size_t n)
{
    return v < 0 ? 0 : v > (double)(n - 1) ? n - 1 : (size_t)v;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: peer_implicit TREE.swc DIVISOR OUT.ply [MAX_VOXELS]\n");
        return 1;
    }
    double divisor = atof(argv[2]), maxvox = argc > 4 ? atof(argv[4]) : 3e8;
    int verify = argc > 5 && !strcmp(argv[5], "verify");
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *tree;
    if (!ctx || tt_swc_read(ctx, argv[1], &tree))
        return peer_fail("peer_implicit", ctx);
    double t0 = peer_now();
    const tt_section *s = tt_tree_sections(tree);
    const tt_segment *g = tt_tree_segments(tree);
    size_t ns = tt_tree_section_count(tree), ng = tt_tree_segment_count(tree);
    double rmin = INFINITY, lo[3] = {INFINITY, INFINITY, INFINITY};
    double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < ns; i++) {
        rmin = fmin(rmin, s[i].r);
        for (int a = 0; a < 3; a++)
            lo[a] = fmin(lo[a], s[i].c[a] - s[i].r), hi[a] = fmax(hi[a], s[i].c[a] + s[i].r);
    }
    double h = rmin / divisor, far = 2 * h;
    size_t dim[3];
    double nvox = 1;
    for (int a = 0; a < 3; a++) {
        lo[a] -= 2 * h;
        dim[a] = (size_t)ceil((hi[a] + 2 * h - lo[a]) / h) + 1;
        nvox *= (double)dim[a];
    }
    if (nvox > maxvox) {
        printf("skipped: grid %zux%zux%zu = %.3g voxels (h %.4g mm) > %.3g\n", dim[0], dim[1],
               dim[2], nvox, h, maxvox);
        return 3;
    }
    size_t n = dim[0] * dim[1] * dim[2];
    float *vox = malloc(n * sizeof *vox);
    if (!vox) {
        fprintf(stderr, "peer_implicit: out of memory for %zu voxels\n", n);
        return 2;
    }
    for (size_t i = 0; i < n; i++)
        vox[i] = (float)far;
    size_t evaluated = 0;
    for (size_t k = 0; k < ng; k++)
        for (uint32_t i = g[k].first; i + 1 < g[k].first + g[k].count; i++) {
            const tt_section *a = &s[i], *b = &s[i + 1];
            size_t i0[3], i1[3];
            for (int d = 0; d < 3; d++) {
                double m0 = fmin(a->c[d] - a->r, b->c[d] - b->r) - 2 * h;
                double m1 = fmax(a->c[d] + a->r, b->c[d] + b->r) + 2 * h;
                i0[d] = clampi(floor((m0 - lo[d]) / h), dim[d]);
                i1[d] = clampi(ceil((m1 - lo[d]) / h), dim[d]);
            }
            for (size_t z = i0[2]; z <= i1[2]; z++)
                for (size_t y = i0[1]; y <= i1[1]; y++) {
                    float *row = vox + dim[0] * (y + dim[1] * z);
                    double p[3] = {0, lo[1] + (double)y * h, lo[2] + (double)z * h};
                    for (size_t x = i0[0]; x <= i1[0]; x++) {
                        p[0] = lo[0] + (double)x * h;
                        float d = (float)round_cone(p, a->c, a->r, b->c, b->r);
                        if (d < row[x])
                            row[x] = d;
                    }
                    evaluated += i1[0] - i0[0] + 1;
                }
        }
    double t1 = peer_now();
    peer_tris tris = {0, 0, NULL, NULL};
    double sp[3] = {h, h, h};
    if (peer_contour(vox, dim, sp, 0.0, 0, 0, 0, &tris)) {
        fprintf(stderr, "peer_implicit: contouring failed\n");
        return 2;
    }
    double t2 = peer_now();
    if (verify) {
        tt_ideal *id;
        if (tt_ideal_create(ctx, tree, &id))
            return peer_fail("peer_implicit", ctx);
        size_t checked = 0, sign_bad = 0;
        double worst = 0;
        for (size_t i = 0; i < n; i += 101) {
            if (fabs(vox[i]) >= far)
                continue;
            size_t x = i % dim[0], y = (i / dim[0]) % dim[1], z = i / (dim[0] * dim[1]);
            double p[3] = {lo[0] + (double)x * h, lo[1] + (double)y * h, lo[2] + (double)z * h};
            double d = tt_ideal_distance(id, p, NULL);
            checked++;
            if ((d > 1e-6 * h && vox[i] < -1e-6 * h) || (d < -1e-6 * h && vox[i] > 1e-6 * h))
                sign_bad++;
            if (d > 0 && fabs(d - vox[i]) > worst)
                worst = fabs(d - vox[i]);
        }
        printf("verify: %zu voxels near the surface, %zu sign mismatches, outside max |grid - "
               "tt_ideal| = %.3g mm (h %.3g mm)\n", checked, sign_bad, worst, h);
        tt_ideal_destroy(id);
    }
    free(vox);
    char comment[128];
    snprintf(comment, sizeof comment, "peer_implicit: h = r_min/%g = %g mm", divisor, h);
    if (peer_write(ctx, &tris, NULL, lo, argv[3], comment))
        return peer_fail("peer_implicit", ctx);
    printf("h=%.5g grid=%zux%zux%zu voxels=%.4g evaluated=%zu sample_s=%.3f contour_s=%.3f "
           "triangles=%zu\n",
           h, dim[0], dim[1], dim[2], nvox, evaluated, t1 - t0, t2 - t1, tris.ntris);
    free(tris.points);
    free(tris.tris);
    tt_tree_destroy(tree);
    tt_context_destroy(ctx);
    return 0;
}
