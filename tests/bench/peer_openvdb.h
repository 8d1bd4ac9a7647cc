/* The OpenVDB narrow-band route, behind a C interface (peer_openvdb.cxx):
 * the caller's signed distance sampled on a sparse grid in a narrow band
 * around each primitive's box, the grid meshed by openvdb::tools::volumeToMesh
 * at level 0.  Benchmarks only (bench_openvdb). */
#ifndef TT_BENCH_PEER_OPENVDB_H
#define TT_BENCH_PEER_OPENVDB_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The signed distance (mm) at p to primitive `prim` (its own shape only):
 * the grid keeps the minimum over the primitives, i.e. the union. */
typedef double (*pvdb_dist_fn)(void *user, size_t prim, const double p[3]);

typedef struct pvdb_mesh {
    double *points;   /* [3 npoints] (malloc) */
    uint32_t *tris;   /* [3 ntris] (malloc): quads split 0-1-2, 0-2-3 */
    size_t npoints, ntris;
    size_t active_voxels;
    double seconds_sample, seconds_mesh;
} pvdb_mesh;

/* boxes[6 i ..]: primitive i's bounding box (min xyz, max xyz), mm; voxel:
 * the grid step (mm); band: half-width of the narrow band in voxels.
 * 0 on success, else -1 with a message in err[256]. */
int pvdb_mesh_union(size_t nprim, const double *boxes, pvdb_dist_fn dist, void *user, double voxel,
                    double band, pvdb_mesh *out, char err[256]);
void pvdb_mesh_free(pvdb_mesh *m);

#ifdef __cplusplus
}
#endif
#endif
