/* peer_volume: 3D Slicer's segment-and-contour route as a peer of
 * `tubetree run`: threshold segmentation (LOW <= HU <= HIGH), keep the
 * largest island, closed surface by vtkFlyingEdges3D on the labelmap and
 * vtkWindowedSincPolyDataFilter (Slicer's defaults: smoothing factor 0.5 =
 * pass band 10^-2, 20 iterations), in LPS mm.
 *   peer_volume CT.{dicom dir,nii.gz,nrrd,mha} LOW HIGH OUT.ply
 * The largest island is taken on the surface (vtkPolyDataConnectivityFilter,
 * before smoothing), which equals the largest labelmap island's boundary. */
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
    size_t n = tt_volume_voxel_count(&v);
    float *mask = malloc(n * sizeof *mask);
    if (!mask)
        return 2;
    size_t inside = 0;
    for (size_t i = 0; i < n; i++) {
        mask[i] = v.data[i] >= low && v.data[i] <= high;
        inside += mask[i] > 0;
    }
    peer_tris tris = {0, 0, NULL, NULL};
    if (peer_contour(mask, v.dim, v.spacing, 0.5, 20, 0.01, 1, &tris)) {
        fprintf(stderr, "peer_volume: contouring failed\n");
        return 2;
    }
    double t2 = peer_now();
    free(mask);
    if (peer_write(ctx, &tris, v.direction, v.origin, argv[4],
                   "peer_volume: threshold + vtkFlyingEdges3D + vtkWindowedSincPolyDataFilter"))
        return peer_fail("peer_volume", ctx);
    printf("dim=%zux%zux%zu inside=%zu read_s=%.3f segment_contour_s=%.3f triangles=%zu\n",
           v.dim[0], v.dim[1], v.dim[2], inside, t1 - t0, t2 - t1, tris.ntris);
    free(tris.points), free(tris.tris);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
