/* glTF 2.0 binary (.glb) writer and reader for tubetree meshes (own C).
 * The transform from tubetree's LPS millimetres to glTF (metres, +Y up,
 * right-handed, the patient facing +Z) and back:
 *     gx = x / 1000,  gy = z / 1000,  gz = -y / 1000
 *     x = 1000 gx,    y = -1000 gz,   z = 1000 gy
 * (L -> +X, S -> +Y, A -> +Z; a rotation, det +1, so winding is kept). */
#ifndef TT_GLTF_H
#define TT_GLTF_H

#include "tubetree/mesher.h"

/* mesh: triangles (normals used if set).  Positions, normals (float32),
 * uint32 indices, accessor min/max; one node, one mesh, one primitive.
 * asset.extras.tubetree = {"source_space": "LPS", "unit": "m",
 * "from_lps_mm": 4x4 column-major matrix, "comment": ...}.
 * Written through a temporary file. */
tt_status tt_gltf_write(tt_context *ctx, const tt_mesh *mesh, const char *path, const char *comment);

/* Reads mesh 0, primitive 0 (triangles, float VEC3 POSITION, optional
 * NORMAL, indices of any unsigned type or none) of a .glb and converts the
 * points back to LPS mm (inverse transform above). */
tt_status tt_gltf_read(tt_context *ctx, const char *path, tt_mesh *out);

#endif
