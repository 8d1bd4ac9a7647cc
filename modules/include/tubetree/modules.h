/*
 * tubetree modules — the third floor: pipeline stages and their registry, and
 * the adapters to OpenSubdiv (subdivision), VTK (mesh and centerline files)
 * and GDCM (DICOM Surface Segmentation).  Same conventions as mesher.h.
 */
#ifndef TUBETREE_MODULES_H
#define TUBETREE_MODULES_H

#include "tubetree/extraction.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* Subdivision (owner: osd).  Catmull–Clark with OpenSubdiv (Far layer),     */
/* radius-true rings and the radius-exact fit to the ideal surface.          */
/* ======================================================================== */

/* The ring scale the tiler should use (tt_tile_options.ring_scale) so that a
 * straight tube's Catmull–Clark LIMIT surface has the input radius on average.
 * A closed ring of 4 control points at radius R has the uniform cubic B-spline
 * limit curve, radius R·(2+cos 2π/4)/3 = 0.667 R at the control directions and
 * R·22√2/48 = 0.648 R between them; the factor is 1 / (mean radius of that
 * curve for R = 1) ≈ 1.52.  The limit cross-section then deviates about
 * ±1.5 % from a circle (fit removes that). */
double tt_ring_scale_for_limit(void);

typedef enum tt_fit_mode {
    TT_FIT_NONE = 0,  /* plain Catmull–Clark (the paper)                        */
    TT_FIT_IDEAL = 1  /* move the final vertices onto the ideal surface (default) */
} tt_fit_mode;

typedef struct tt_subdivide_options {
    int level;             /* uniform levels 0..10 (default 2; 0 = the base mesh)     */
    int limit;             /* project the final level onto the limit surface, normals
                              from the limit tangents (default 0)                     */
    tt_fit_mode fit;       /* default TT_FIT_IDEAL; needs the tree (NULL tree: skipped
                              with a warning)                                           */
    double fit_blend_start;/* no fit closer than this to a joint centre, in joint radii
                              (default 0.8)                                           */
    double fit_blend_end;  /* full fit from this distance on (default 2.0); smoothstep
                              in between.  Also the tube/joint border of tt_fidelity. */
    double fit_max_step;   /* largest total move of one vertex along its normal, in
                              local radii (default 0.2)                               */
    int fit_iterations;    /* root-finding steps along the normal (default 3)         */
} tt_subdivide_options;

void tt_subdivide_options_default(tt_subdivide_options *opt);

/* Distance of mesh vertices to the ideal surface relative to the local radius
 * (|signed distance| / radius of the closest round cone).  Vertices closer to
 * a joint centre (node with >= 2 children) than joint_zone joint radii are
 * "joint", all others "tube". */
typedef struct tt_fidelity {
    size_t tube_vertices, joint_vertices;
    double tube_mean_signed;  /* mean signed relative distance (+ = outside, too thick) */
    double tube_p95, tube_max;
    double joint_p95, joint_max;
} tt_fidelity;

tt_status tt_measure_fidelity(tt_context *ctx, const tt_mesh *mesh, const tt_tree *tree,
                              double joint_zone, tt_fidelity *out);

typedef struct tt_subdivide_stats {
    int level;
    size_t base_faces, faces, points;
    int fitted;              /* the fit ran                                            */
    size_t moved_vertices;   /* vertices the fit moved (weight > 0)                    */
    double max_step;         /* largest total move by the fit, in local radii          */
    tt_fidelity before_fit;  /* of the refined (limit) mesh; zero unless fitted        */
    tt_fidelity after_fit;   /* of the output; zero unless fitted                      */
    double seconds_refine, seconds_fit, seconds;
} tt_subdivide_stats;

/* Subdivide `base` (quads from tt_tile, or any consistently oriented quad or
 * triangle mesh) into `out` (initialised; replaced): quads, 4^level × Q of them
 * for a quad base, face_segment carried over, unit normals always set (from
 * the limit tangents with opt->limit, else area-weighted from the faces).
 * tree: the tree the base was tiled from, for the fit (may be NULL).
 * opt and stats may be NULL.  Output orientation = base orientation. */
tt_status tt_subdivide(tt_context *ctx, const tt_mesh *base, const tt_tree *tree,
                       const tt_subdivide_options *opt, tt_mesh *out, tt_subdivide_stats *stats);

/* Area-weighted unit vertex normals of a quad/triangle mesh (allocates
 * mesh->normals if absent). */
tt_status tt_mesh_compute_normals(tt_context *ctx, tt_mesh *mesh);

/* ======================================================================== */
/* Mesh export (owner: osd).  Coordinates are LPS mm inside tubetree; the    */
/* space option converts at the file.  Every file names its space.          */
/*   .vtp  VTK XML PolyData (vtkXMLPolyDataWriter, binary), point normals,  */
/*         field-data string array SPACE = "LPS"/"RAS"                      */
/*   .vtk  legacy VTK (vtkPolyDataWriter), header line "... SPACE=LPS"      */
/*   .stl  binary STL, triangles, 80-byte header "... SPACE=LPS"            */
/*   .obj .ply  tt_mesh_write (comment "SPACE=LPS"); quads unless triangles */
/*   .glb  glTF 2.0 binary: triangles, metres, +Y up.  Fixed transform from  */
/*         LPS mm (the space option does not apply; the patient faces +Z):   */
/*            gx = x/1000, gy = z/1000, gz = -y/1000   (a rotation, det +1)  */
/*         inverse:  x = 1000 gx, y = -1000 gz, z = 1000 gy.                 */
/*         asset.extras.tubetree records it.                                 */
#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_MODULES_H */
