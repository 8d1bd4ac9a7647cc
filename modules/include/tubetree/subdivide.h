/*
 * tubetree subdivide — subdivision: Catmull–Clark through OpenSubdiv, then
 * the radius-exact fit (tubetree/fit.h).
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_SUBDIVIDE_H
#define TUBETREE_SUBDIVIDE_H

#include "tubetree/mesher.h"
#include "tubetree/fit.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* Subdivision.  Catmull–Clark with OpenSubdiv (Far layer),     */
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
    double fit_blend_start;/* joint weight and step closer than this to a joint
                              centre, in joint radii (default 0.8)                   */
    double fit_blend_end;  /* full fit from this distance on (default 2.0); smoothstep
                              in between                                              */
    double fit_joint_weight; /* weight of the fit closer than blend_start (default 1)  */
    int fit_check;         /* guard against new self-intersections: the face pairs the
                              fit makes intersect (exact test over the moved faces'
                              neighbourhoods) have their moves halved until none is
                              left (default 1)                                        */
    double fit_max_step;   /* largest move of one vertex along its normal, in local
                              radii, on tube parts (default 0.3)                      */
    double fit_max_step_joint; /* the same closer than blend_start (default 1)        */
    int fit_iterations;    /* distance evaluations per vertex to find the ideal surface
                              along its normal (default 16)                           */
    int fit_relax;         /* rounds of tangential smoothing of the joint regions, each
                              followed by another projection onto the closest point
                              (default 8; 0 = one projection)                         */
} tt_subdivide_options;

void tt_subdivide_options_default(tt_subdivide_options *opt);

/* tt_fidelity, tt_measure_fidelity and TT_JOINT_ZONE: tubetree/fit.h. */

typedef struct tt_subdivide_stats {
    int level;
    size_t base_faces, faces, points;
    int fitted;              /* the fit ran                                            */
    size_t moved_vertices;   /* vertices the fit moved (weight > 0)                    */
    double max_step;         /* largest total move by the fit, in local radii          */
    size_t fit_unreached;    /* vertices with no ideal surface within their step limit
                                along the normal (left where they were)              */
    size_t fit_spanned;      /* vertices whose projection folded a face: smoothed
                                between their projected neighbours instead            */
    size_t fit_folds_held;   /* faces the fit would have folded: their moves halved    */
    size_t fit_guard_held;   /* new intersecting face pairs the guard held back        */
    size_t fit_regrown;      /* held-back moves doubled again where that folds no face
                                and meets none anew                                   */
    size_t fit_new_intersections; /* new intersecting pairs left (0; with fit_check)   */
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

/* The memory guard of subdivision: the peak bytes per output face of a run
 * (tile, subdivide, fit, check, export), an upper bound. */
#define TT_BYTES_PER_FACE 512
/* The default face limit for this machine: half its physical memory at
 * TT_BYTES_PER_FACE (sysconf; 4e8 when unknown). */
uint64_t tt_machine_max_faces(void);
/* TT_ERR_LIMIT (naming the level, the faces and bytes estimated and the
 * limit) when subdividing base_faces faces of face_size `level` times would
 * make more faces than the context's TT_LIMIT_MESH_FACES.  tt_subdivide and
 * preparation's verification call it before they allocate. */
tt_status tt_subdivide_guard(tt_context *ctx, size_t base_faces, unsigned face_size, int level);

/* For tt_prepare_options.surface (user = const tt_subdivide_options *): tile
 * the prepared tree (at tt_ring_scale_for_limit() when level > 0) and
 * subdivide it, so preparation verifies the surface the pipeline outputs.
 * The prepare stage passes fit = TT_FIT_NONE: the fit (to the fit target,
 * which verification cannot see) makes no new intersecting pair — its guard
 * holds moves back until every pair left was one of the plain surface — so
 * a clean plain surface gives a clean fitted one.  With TT_FIT_IDEAL it
 * would fit to the prepared tree. */
tt_status tt_prepare_subdivided_surface(tt_context *ctx, const tt_tree *prepared, void *user,
                                        tt_mesh *surface);

/* Prepare `in` for the surface `so` will make, as the pipeline's prepare
 * stage does: tt_prepare_with_target with opt (NULL = defaults) whose
 * verification checks that surface — the base mesh for so->level 0 (or so
 * NULL), else the plain subdivided one (tt_prepare_subdivided_surface with
 * so's level and limit, fit = TT_FIT_NONE; opt's surface hook is replaced).
 * Then tile *out (ring_scale tt_ring_scale_for_limit() when level > 0) and
 * give tt_subdivide *fit_target as its tree.  Outputs as tt_prepare_with_target. */
tt_status tt_prepare_for_surface(tt_context *ctx, const tt_tree *in, const tt_prepare_options *opt,
                                 const tt_subdivide_options *so, tt_tree **out,
                                 tt_tree **fit_target, tt_prepare_stats *stats);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_SUBDIVIDE_H */
