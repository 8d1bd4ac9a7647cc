/* Thin VTK adapters for the peer benchmarks (peer_vtk.cxx): the filters the
 * peers run, nothing of our own.  Outputs are triangle soups in the given
 * coordinates (malloc'd; the caller frees points and tris with free()). */
#ifndef TT_BENCH_PEER_VTK_H
#define TT_BENCH_PEER_VTK_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct peer_tris {
    size_t npoints, ntris;
    double *points;  /* [3 * npoints] */
    uint32_t *tris;  /* [3 * ntris]   */
} peer_tris;

/* vtkFlyingEdges3D of vox (x fastest) at `level`, voxel (i,j,k) at
 * (i,j,k) .* spacing; then, when smooth_iterations > 0, vtkWindowedSincPolyData-
 * Filter (pass band, normalized coordinates, non-manifold smoothing: the
 * settings of 3D Slicer's closed-surface conversion); largest_region keeps the
 * largest connected piece (vtkPolyDataConnectivityFilter).  Returns 0 on success. */
int peer_contour(const float *vox, const size_t dim[3], const double spacing[3], double level,
                 int smooth_iterations, double pass_band, int largest_region, peer_tris *out);

/* vtkTubeFilter (radius by absolute scalar, `sides` sides, no caps) on
 * npolys polylines: polyline k is points [offsets[k], offsets[k+1]) of xyz /
 * radius; then vtkTriangleFilter (strips to triangles). */
int peer_tubes(size_t npolys, const size_t *offsets, const double *xyz, const double *radius,
               int sides, peer_tris *out);

#ifdef __cplusplus
}
#endif
#endif
