/*
 * tubetree fit — the radius-exact fit of a refined mesh to the ideal surface
 * of its tree (the union of round cones, tt_ideal), and the fidelity measure
 * it is judged by.  Pure C on the mesher floor (libc, libm); modules'
 * tt_subdivide runs it after Catmull–Clark.  Same conventions as mesher.h.
 */
#ifndef TUBETREE_FIT_H
#define TUBETREE_FIT_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* Fidelity: the distance of mesh vertices to the ideal surface relative to  */
/* the local radius (|signed distance| / radius of the closest round cone).  */
/* Vertices closer to a joint centre (node with >= 2 children) than          */
/* joint_zone joint radii are "joint", all others "tube".                    */
/* ------------------------------------------------------------------------ */

/* The joint zone of the fit's statistics, in joint radii. */
#define TT_JOINT_ZONE 2.0

typedef struct tt_fidelity {
    size_t tube_vertices, joint_vertices;
    double tube_mean_signed;  /* mean signed relative distance (+ = outside, too thick) */
    double tube_p95, tube_max;
    double joint_p95, joint_max;
} tt_fidelity;

tt_status tt_measure_fidelity(tt_context *ctx, const tt_mesh *mesh, const tt_tree *tree,
                              double joint_zone, tt_fidelity *out);

/* ------------------------------------------------------------------------ */
/* The fit.  Every vertex moves onto the ideal surface: on tube parts along  */
/* its normal to the first crossing, in joint regions and at caps to the     */
/* closest point, with rounds of tangential smoothing between projections;  */
/* moves are weighted and limited by the distance to the nearest joint, and */
/* moves that fold a face or (check) make a new intersecting face pair are  */
/* held back locally, then grown again where that is clean.                 */
/* ------------------------------------------------------------------------ */
typedef struct tt_fit_options {
    double blend_start;    /* joint weight and step closer than this to a joint
                              centre, in joint radii (default 0.8)                   */
    double blend_end;      /* full fit from this distance on (default 2.0); smoothstep
                              in between                                              */
    double joint_weight;   /* weight of the fit closer than blend_start (default 1)  */
    int check;             /* guard against new self-intersections: the face pairs the
                              fit makes intersect (exact test over the moved faces'
                              neighbourhoods) have their moves halved until none is
                              left (default 1)                                        */
    double max_step;       /* largest move of one vertex along its normal, in local
                              radii, on tube parts (default 0.3)                      */
    double max_step_joint; /* the same closer than blend_start (default 1)            */
    int iterations;        /* distance evaluations per vertex to find the ideal surface
                              along its normal (default 16)                           */
    int relax;             /* rounds of tangential smoothing of the joint regions, each
                              followed by another projection onto the closest point
                              (default 8; 0 = one projection)                         */
} tt_fit_options;

void tt_fit_options_default(tt_fit_options *opt);

typedef struct tt_fit_stats {
    size_t moved_vertices;   /* vertices the fit moved (weight > 0)                    */
    double max_step;         /* largest total move, in local radii                    */
    size_t unreached;        /* vertices with no ideal surface within their step limit
                                along the normal (left where they were)              */
    size_t spanned;          /* vertices whose projection folded a face: smoothed
                                between their projected neighbours instead            */
    size_t folds_held;       /* faces the fit would have folded: their moves halved    */
    size_t guard_held;       /* new intersecting face pairs the guard held back        */
    size_t regrown;          /* held-back moves doubled again where that folds no face
                                and meets none anew                                   */
    size_t new_intersections;/* new intersecting pairs left (0; with check)            */
    tt_fidelity before;      /* of the mesh as it came (joint zone TT_JOINT_ZONE)      */
    tt_fidelity after;       /* of the fitted mesh                                     */
} tt_fit_stats;

/* Moves the vertices of `mesh` (quads or triangles, consistently oriented)
 * onto the ideal surface of `tree`.  mesh->normals must be set (unit vertex
 * normals, e.g. tt_mesh_compute_normals); they are recomputed in the joint
 * regions during the relaxation and left stale at the end: the caller
 * recomputes them.  opt NULL = defaults; stats may be NULL.  On error the
 * points are as they came. */
tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_fit_options *opt, tt_fit_stats *stats);

/* Area-weighted unit vertex normals of a quad/triangle mesh (allocates
 * mesh->normals if absent). */
tt_status tt_mesh_compute_normals(tt_context *ctx, tt_mesh *mesh);

#ifdef __cplusplus
}
#endif

#endif
