/* peer_volume: 3D Slicer's segment-and-contour route as a peer of
 * `tubetree run`: threshold segmentation (LOW <= HU <= HIGH), keep the
 * largest island, closed surface by vtkFlyingEdges3D on the labelmap and
 * vtkWindowedSincPolyDataFilter (Slicer's defaults: smoothing factor 0.5 =
 * pass band 10^-2, 20 iterations), in LPS mm.
 *   peer_volume CT.{dicom dir,nii.gz,nrrd,mha} LOW HIGH OUT.ply
 * The largest island is taken on the surface (vtkPolyDataConnectivityFilter,
 * before smoothing), which equals the largest labelmap island's boundary.
 * The labelmap gets a one-voxel empty border (as Slicer pads it), so the
 * surface closes where the mask touches the volume's edge. */
#include "bench_peer.h"
#include "tubetree/extraction.h"

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: peer_volume CT LOW HIGH OUT.ply\n");
        return 1;
    }
    double low = atof(argv[2]), high = atof(argv[3]);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    double t0 = peer_now();
    if (!ctx || tt_volume_read(ctx, argv[1], NULL, &v))
        return peer_fail("peer_volume", ctx);
    double t1 = peer_now();
    size_t pd[3] = {v.dim[0] + 2, v.dim[1] + 2, v.dim[2] + 2};
    float *mask = calloc(pd[0] * pd[1] * pd[2], sizeof *mask);
    if (!mask)
        return 2;
    size_t inside = 0;
    for (size_t k = 0; k < v.dim[2]; k++)
        for (size_t j = 0; j < v.dim[1]; j++)
            for (size_t i = 0; i < v.dim[0]; i++) {
                float hu = v.data[i + v.dim[0] * (j + v.dim[1] * k)];
                int in = hu >= low && hu <= high;
                mask[(i + 1) + pd[0] * ((j + 1) + pd[1] * (k + 1))] = (float)in;
                inside += (size_t)in;
            }
    /* padded voxel (0,0,0) is voxel (-1,-1,-1) of the volume */
    double o[3];
    for (int r = 0; r < 3; r++)
        o[r] = v.origin[r] - (v.direction[3 * r] * v.spacing[0] +
                              v.direction[3 * r + 1] * v.spacing[1] +
                              v.direction[3 * r + 2] * v.spacing[2]);
    peer_tris tris = {0, 0, NULL, NULL};
    if (peer_contour(mask, pd, v.spacing, 0.5, 20, 0.01, 1, &tris)) {
        fprintf(stderr, "peer_volume: contouring failed\n");
        return 2;
    }
    double t2 = peer_now();
    free(mask);
    if (peer_write(ctx, &tris, v.direction, o, argv[4],
                   "peer_volume: threshold + vtkFlyingEdges3D + vtkWindowedSincPolyDataFilter"))
        return peer_fail("peer_volume", ctx);
    printf("dim=%zux%zux%zu inside=%zu read_s=%.3f segment_contour_s=%.3f triangles=%zu\n",
           v.dim[0], v.dim[1], v.dim[2], inside, t1 - t0, t2 - t1, tris.ntris);
    free(tris.points), free(tris.tris);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
