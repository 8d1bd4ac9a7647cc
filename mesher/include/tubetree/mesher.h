/*
 * tubetree mesher — the ground floor: pure C11, libc and libm only.
 *
 * This header is the whole public contract of libtt_mesher:
 *   - tt_status and tt_context (error message, warnings, limits, allocator),
 *   - tt_tree   (vessel-centerline tree: segments of circular cross-sections),
 *   - tt_mesh   (points and faces; quads from the tiler),
 *   - tiling    (Felkel, Wegenkittl, Bühler: Surface Models of Tube Trees, §2),
 *   - the mesh checker, SWC and OBJ/PLY I/O, atomic output files.
 *
 * Conventions (the same across all tubetree headers)
 *   - Every fallible function returns tt_status.  On failure the context holds a
 *     message naming the input and the problem (tt_context_message()); outputs
 *     are left untouched or empty, never half-filled.
 *   - Who allocates frees.  create/destroy for heap objects (destroy accepts
 *     NULL), init/free for caller-owned structs (free accepts a zeroed struct).
 *   - Coordinates are millimetres in LPS (DICOM/ITK patient space) unless a
 *     function says otherwise; conversion happens only at export.
 *   - Indices are 0-based uint32_t; sizes are size_t.
 *   - No function keeps a pointer to its arguments after it returns.
 */
#ifndef TUBETREE_MESHER_H
#define TUBETREE_MESHER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TT_VERSION_MAJOR 0
#define TT_VERSION_MINOR 1
#define TT_VERSION_PATCH 0
#define TT_VERSION_STRING "0.1.0"

/* ------------------------------------------------------------------------ */
/* Status codes.  APPEND ONLY: values are stable across releases and are    */
/* the process exit codes of the tubetree CLI (documented in the README).   */
/* ------------------------------------------------------------------------ */
typedef enum tt_status {
    TT_OK = 0,
    TT_ERR_USAGE = 1,       /* bad arguments to a function or a command      */
    TT_ERR_IO = 2,          /* a file could not be opened, read or written    */
    TT_ERR_PARSE = 3,       /* malformed input file (message names the line)  */
    TT_ERR_INVALID = 4,     /* well-formed input with invalid values          */
    TT_ERR_TOPOLOGY = 5,    /* tree structure invalid: cycle, missing parent  */
    TT_ERR_NOMEM = 6,       /* allocation failed                              */
    TT_ERR_LIMIT = 7,       /* a configured limit (nodes, voxels, output)     */
    TT_ERR_UNSUPPORTED = 8, /* valid input this build cannot handle           */
    TT_ERR_NOT_FOUND = 9,   /* nothing to work on: no series, no vessel, ...  */
    TT_ERR_MESH = 10,       /* a mesh check failed (not a 2-manifold, ...)    */
    TT_ERR_EXISTS = 11,     /* output exists and overwriting was not allowed  */
    TT_ERR_INTERNAL = 12,   /* a bug: please report with the input            */
    TT_ERR_CANCELLED = 13   /* the caller cancelled the run (progress callback) */
} tt_status;

/* Stable short name of a status ("TT_ERR_PARSE"); never NULL. */
const char *tt_status_name(tt_status status);

/* ------------------------------------------------------------------------ */
/* Context: one per thread of use.  Holds the last error message, a list of */
/* warnings, limits and the allocator.  Never global.                        */
/* ------------------------------------------------------------------------ */
typedef struct tt_allocator {
    void *(*alloc)(void *user, size_t size);            /* like malloc  */
    void *(*realloc)(void *user, void *p, size_t size); /* like realloc */
    void (*free)(void *user, void *p);                  /* like free    */
    void *user;
} tt_allocator;

typedef enum tt_limit {
    TT_LIMIT_TREE_NODES = 0,   /* cross-sections in a tree      (default 5e7)  */
    TT_LIMIT_MESH_FACES = 1,   /* faces of any produced mesh    (default 4e8)  */
    TT_LIMIT_VOXELS = 2,       /* voxels of a volume            (default 2e9)  */
    TT_LIMIT_OUTPUT_BYTES = 3, /* bytes of one output file      (default 16e9) */
    TT_LIMIT_COUNT_ = 4
} tt_limit;

typedef struct tt_context tt_context;

/* NULL allocator = malloc/realloc/free.  Returns NULL only when out of memory. */
tt_context *tt_context_create(const tt_allocator *allocator);
void tt_context_destroy(tt_context *ctx);

/* Last error message ("" when none).  Valid until the next call on ctx. */
const char *tt_context_message(const tt_context *ctx);
/* Status of the last error recorded (TT_OK when none). */
tt_status tt_context_status(const tt_context *ctx);
/* Record an error: formats the message, returns `status` for `return tt_error(...)`. */
tt_status tt_error(tt_context *ctx, tt_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void tt_clear_error(tt_context *ctx);

/* Warnings: non-fatal findings ("repaired 3 duplicate points"), kept in order. */
void tt_warn(tt_context *ctx, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
size_t tt_warning_count(const tt_context *ctx);
const char *tt_warning(const tt_context *ctx, size_t i); /* NULL if i out of range */
void tt_clear_warnings(tt_context *ctx);

void tt_context_set_limit(tt_context *ctx, tt_limit which, uint64_t value);
uint64_t tt_context_limit(const tt_context *ctx, tt_limit which);

/* Allocation through the context's allocator (size 0 returns NULL, not an error). */
void *tt_alloc(tt_context *ctx, size_t size);
void *tt_calloc(tt_context *ctx, size_t count, size_t size); /* overflow-checked */
void *tt_realloc(tt_context *ctx, void *p, size_t size);
void tt_free(tt_context *ctx, void *p);

/* ------------------------------------------------------------------------ */
/* The tree (paper §2.1).  A tree is a set of segments.  A segment is a     */
/* list of circular cross-sections from its start node to its end node.      */
/* A child segment's first cross-section IS its parent's last one (the      */
/* joint), stored again so that every segment is contiguous.  Several roots */
/* are several trees ("components"), meshed separately.                      */
/* ------------------------------------------------------------------------ */
typedef struct tt_section {
    double c[3]; /* centre, mm */
    double r;    /* radius, mm, > 0 */
} tt_section;

typedef struct tt_segment {
    int32_t parent;       /* parent segment, -1 for a root segment           */
    int32_t first_child;  /* first child segment, -1 for a leaf              */
    int32_t next_sibling; /* next child of the same parent, -1 at the end    */
    int32_t component;    /* which tree (0-based, in order of roots)         */
    uint32_t first;       /* index of its first section in tt_tree_sections  */
    uint32_t count;       /* number of sections, >= 2 (first is the joint)   */
    int64_t source_id;    /* id of the end node in the source (SWC id), or -1 */
} tt_segment;

typedef struct tt_tree tt_tree;

tt_status tt_tree_create(tt_context *ctx, tt_tree **out);
void tt_tree_destroy(tt_tree *tree);

/* Append a segment.  parent = -1 starts a new tree: `sections` holds n >= 2
 * cross-sections.  Otherwise parent is an existing segment index and
 * `sections` holds the n >= 1 cross-sections AFTER the joint; the joint
 * (the parent's last section) is prepended.  *index receives the new segment
 * index (may be NULL).  Checks finiteness and r > 0. */
tt_status tt_tree_add_segment(tt_context *ctx, tt_tree *tree, int32_t parent,
                              size_t n, const tt_section *sections, int32_t *index);

/* Build a tree from SWC-like points: point i has centre xyz[3i..3i+2],
 * radius[i] and parent[i] (an index into the same arrays, or -1 for a root).
 * A point with one child is an ordinary cross-section; a point with >= 2
 * children (or none) ends a segment.  Points may be in any order.  Errors:
 * parent out of range, cycles (including self-parent), r <= 0 or not finite,
 * coordinates not finite, a root without children (message names the point
 * by ids[i] when ids != NULL, else by index). */
tt_status tt_tree_from_points(tt_context *ctx, size_t n, const double *xyz,
                              const double *radius, const int64_t *parent,
                              const int64_t *ids, tt_tree **out);

/* The inverse of tt_tree_from_points, for bindings and exchange: one point
 * per cross-section (a joint's copies are one point), segments in order,
 * every parent before its children; parent[i] is an index into the same
 * arrays, -1 for a root.  *n = sections - (segments - components).  The
 * arrays xyz[3n], radius[n] and parent[n] are tt_alloc'ed (tt_free each);
 * all NULL and *n = 0 for an empty tree.  tt_tree_from_points of them gives
 * the same tree (single-child joints aside, as with SWC). */
tt_status tt_tree_to_points(tt_context *ctx, const tt_tree *tree, size_t *n, double **xyz,
                            double **radius, int64_t **parent);

size_t tt_tree_segment_count(const tt_tree *tree);
size_t tt_tree_section_count(const tt_tree *tree); /* including joint copies */
size_t tt_tree_component_count(const tt_tree *tree);
const tt_segment *tt_tree_segments(const tt_tree *tree); /* [segment_count] */
const tt_section *tt_tree_sections(const tt_tree *tree); /* [section_count] */
/* Slabs S = sum over segments of (count - 1). */
size_t tt_tree_slab_count(const tt_tree *tree);
/* Deep copy. */
tt_status tt_tree_clone(tt_context *ctx, const tt_tree *tree, tt_tree **out);
/* Multiply every coordinate and radius by s (units: cm -> mm is s = 10). */
void tt_tree_scale(tt_tree *tree, double s);

/* ------------------------------------------------------------------------ */
/* The mesh.  A caller-owned struct: tt_mesh_init, then a producer fills it, */
/* tt_mesh_free releases it.  Faces are all quads (face_size 4) or all      */
/* triangles (face_size 3), counter-clockwise seen from outside.            */
/* ------------------------------------------------------------------------ */
typedef struct tt_mesh {
    size_t point_count;
    size_t face_count;
    unsigned face_size;    /* 4 (quads) or 3 (triangles) */
    double *points;        /* [3 * point_count], mm */
    uint32_t *faces;       /* [face_size * face_count] */
    float *normals;        /* [3 * point_count] unit, or NULL */
    int32_t *face_segment; /* [face_count] tree segment a face came from, or NULL */
    size_t point_capacity, face_capacity;
    tt_context *ctx_; /* allocator owner, set by tt_mesh_reserve; private */
} tt_mesh;

void tt_mesh_init(tt_mesh *mesh);
void tt_mesh_free(tt_mesh *mesh);
/* Make room for at least the given numbers of points and faces (keeps data).
 * with_normals / with_face_segment allocate those arrays too. */
tt_status tt_mesh_reserve(tt_context *ctx, tt_mesh *mesh, size_t points, size_t faces,
                          unsigned face_size, int with_normals, int with_face_segment);
/* Split every quad (a,b,c,d) into (a,b,c),(a,c,d) along its shorter diagonal.
 * `out` is replaced; on failure it is left empty (nothing to free). */
tt_status tt_mesh_triangulate(tt_context *ctx, const tt_mesh *in, tt_mesh *out);

/* ------------------------------------------------------------------------ */
/* Tiling (paper §2.2–§2.3).                                                 */
/* ------------------------------------------------------------------------ */
typedef enum tt_straightest {
    TT_STRAIGHTEST_DIRECTION = 0, /* forward child whose dir0 is closest to n_avg (paper) */
    TT_STRAIGHTEST_DIAMETER = 1,  /* widest forward child                                */
    TT_STRAIGHTEST_SUBTREE = 2    /* forward child with the most sections below it      */
} tt_straightest;

typedef struct tt_tile_options {
    tt_straightest straightest; /* default TT_STRAIGHTEST_DIRECTION */
    int caps;                   /* close root and leaf ends with one quad each (default 0) */
    /* Square vertices are placed at ring_scale * r from the centre.  1.0 puts
     * them on the measured circle (default); a subdivision stage that wants
     * a radius-true limit surface passes its own factor (about 1.5). */
    double ring_scale;
} tt_tile_options;

void tt_tile_options_default(tt_tile_options *opt);

typedef struct tt_tile_stats {
    size_t components;       /* trees (roots) meshed                             */
    size_t segments;         /* n, root segments included                        */
    size_t joints;           /* nodes with >= 1 child (chain joints included)    */
    size_t branching_joints; /* nodes with >= 2 children                         */
    size_t chains;           /* children that are the only child of their joint  */
    size_t straightest;      /* straightest children of branching joints         */
    size_t branches;         /* B: children that are not the straightest         */
    size_t backward;         /* children classified backward                     */
    size_t all_backward_joints; /* joints without a forward child (capped there) */
    size_t leaves;
    size_t cross_sections;   /* sum of m_i (joint copies included)               */
    size_t slabs;            /* S                                                */
    size_t vertices;         /* V                                                */
    size_t quads;            /* Q                                                */
    size_t tilejoint_visits; /* quadrant visits of TileJoint()                   */
    double max_twist_deg;    /* largest rotation between consecutive squares     */
    double seconds;          /* wall time of tt_tile (no file I/O)               */
} tt_tile_stats;

/* Exact output sizes of tt_tile for this tree and options (meshoptimizer-style
 * sizing): points = 4S + 4 per component; faces = 4S - B + caps terms. */
tt_status tt_tile_bound(tt_context *ctx, const tt_tree *tree, const tt_tile_options *opt,
                        size_t *points, size_t *faces);

/* Tile the tree into a quad base mesh with outward normals.  `mesh` must be
 * initialised; its previous content is replaced (a mesh already filled
 * through the same ctx keeps its buffers: tiling again reuses them).  On
 * failure the mesh is empty.  mesh->face_segment gets each face's segment;
 * mesh->normals is NULL.  stats may be NULL.
 * Its per-segment scratch (about 150 bytes per segment) stays with ctx for
 * the next call on the same ctx, until tt_context_destroy.
 * Uses no recursion on the C stack: any depth of tree is fine. */
tt_status tt_tile(tt_context *ctx, const tt_tree *tree, const tt_tile_options *opt,
                  tt_mesh *mesh, tt_tile_stats *stats);

/* ------------------------------------------------------------------------ */
/* The ideal surface: the boundary of the union of round cones (a sphere of  */
/* radius r swept linearly along every slab).  The reference that fidelity  */
/* is measured against and that the radius-exact fit projects onto.         */
/* ------------------------------------------------------------------------ */
typedef struct tt_ideal tt_ideal; /* spatial index over the round cones of a tree */

typedef struct tt_ideal_info {
    double radius;         /* radius of the closest round cone at the closest point */
    double closest[3];     /* closest point on the ideal surface */
    int32_t segment;       /* segment of the closest round cone */
    uint32_t slab;         /* slab index within that segment */
    double joint_distance; /* distance from p to the nearest joint centre (mm), INFINITY if none */
    double joint_radius;   /* radius of that joint's cross-section */
} tt_ideal_info;

tt_status tt_ideal_create(tt_context *ctx, const tt_tree *tree, tt_ideal **out);
void tt_ideal_destroy(tt_ideal *ideal);
/* Signed distance (mm) from p to the ideal surface, negative inside.
 * info may be NULL.  Thread-safe for concurrent calls on one tt_ideal. */
double tt_ideal_distance(const tt_ideal *ideal, const double p[3], tt_ideal_info *info);
/* Many queries near one point (the fit's root finding along a normal): the
 * indices of every round cone whose signed distance at p is within `slack`
 * of the nearest one's.  For every point within s of p, slack = 2 s holds
 * its nearest cone, so tt_ideal_distance_among over the gathered set is
 * exact there.  Writes up to max indices and returns how many qualify (more
 * than max: fall back to tt_ideal_distance); *distance and info (each may be
 * NULL) as tt_ideal_distance(p) gives them.  Thread-safe like the above. */
size_t tt_ideal_gather(const tt_ideal *ideal, const double p[3], double slack, uint32_t *ids,
                       size_t max, double *distance, tt_ideal_info *info);
/* tt_ideal_distance over the cones ids[0..n) only (INFINITY for n = 0);
 * info as there (its joint fields from the whole tree). */
double tt_ideal_distance_among(const tt_ideal *ideal, const uint32_t *ids, size_t n,
                               const double p[3], tt_ideal_info *info);

/* ------------------------------------------------------------------------ */
/* Preparation (before tiling): the paper's "artifacts" (§3-§5) fixed on the */
/* centerlines.  Down-sampling to ~spacing_factor x local diameter (§2.1),   */
/* clean joints (child cross-sections that would overlap the parent's or a  */
/* sibling's tube are skipped, joints closer than their radii merged into   */
/* one n-furcation), bends (cross-sections that would cross each other are  */
/* thinned; bends are sampled densely enough to follow the curve), and      */
/* degenerate input (duplicates, zero-length slabs, 180-degree spikes,      */
/* radius jumps, short segments, nearly parallel siblings) repaired and     */
/* counted.  Iterative: any depth of tree is fine.                          */
/*                                                                          */
/* The guarantee: with verification on (verify_rounds > 0, the default) the */
/* surface tt_prepare verifies (tt_tile at ring_scale, or opt->surface, e.g. */
/* the subdivided surface) has no intersecting face pairs for every input   */
/* that meets the preconditions below; otherwise stats.self_intersections_  */
/* left says how many pairs were left (and a warning names it).             */
/* Verification charges each pair to the joint nearest its faces and widens */
/* that joint (its clearance x 1.5, at most 3 times: the children's first   */
/* sections move out), then merges a short segment (< 2 (r0 + r1)) ending  */
/* there into its start joint, then removes the smallest child subtree     */
/* taking part (counted in branches_removed) and prepares again.  Pairs of  */
/* branches that meet at no joint there (crossing or touching vessels: the  */
/* first precondition broken) are repaired last, by removing the smaller   */
/* subtree of the two (also counted; self_intersections_foreign counts the */
/* pairs of that kind the last round found).                                */
/* Preconditions (checkable: tt_prepare_precondition_violations):          */
/*  - branches stay apart away from their common joint: slabs of different */
/*    branches (chains of segments) are farther apart, axis to axis, than   */
/*    clearance x (ra + rb), except where both lie within 4 joint radii of  */
/*    a joint they share (or of two of their joints closer than 2 (r + r'), */
/*    which preparation merges or widens); cousins and far branches must    */
/*    not touch (no kissing or crossing vessels, no loops);                 */
/*  - a branch does not bend back into itself (tight bends are fine: they   */
/*    are thinned to a mitre); not checked by the function;                 */
/*  - at most 63 children per joint (more is refused).                      */
/* Radius jumps, duplicates, spikes, nearly parallel siblings, joints closer */
/* than their radii and children re-attached inside siblings need no       */
/* precondition: they are repaired.  The tests check seeded random trees    */
/* meeting the preconditions (up to 6 children, branch angles up to 150     */
/* deg, bends, radius jumps) for intersecting face pairs.  The cost of      */
/* verification: joints may be widened (wider joint bulges), some leaf ends */
/* may be lost, and each round costs one preparation, one surface and one   */
/* self-intersection test; a tree full of crossings can use every round    */
/* and still keep pairs.                                                    */
/* ------------------------------------------------------------------------ */
typedef struct tt_prepare_options {
    double spacing_factor;   /* cross-section spacing = factor x local diameter (default 1) */
    int smoothing;           /* light smoothing of densely sampled centerlines (default 1) */
    int merge_joints;        /* merge joints closer than their clearance (default 1) */
    double clearance;        /* cross-sections count as balls of clearance x r (default 1.25) */
    double max_radius_slope; /* |dr/ds| above this is a radius jump, lowered (default 0.5) */
    double bend_tolerance;   /* max chord deviation on bends, x r (default 0.02) */
    double parallel_deg;     /* siblings whose first directions differ less are "parallel" (15) */
    /* Verification: tile the prepared tree, find intersecting face pairs and
     * widen the joints they sit at (clearance x 1.5 there, merging a short
     * segment into its start joint), then prepare again; at most
     * verify_rounds times (default 16, 0 = off: the geometric rules only).
     * Pairs still left then: up to 8 more rounds that remove, of each pair,
     * the branch that is not the root (the smaller subtree), each counted in
     * branches_removed — never a main vessel (below). */
    int verify_rounds;
    /* Main vessels are never removed, by verification or by the short-leaf
     * rule: a root segment, the segment nearest keep_point (the
     * extraction's seed; has_keep_point), and every branch whose radius
     * (the mean of its own sections) is at least keep_radius_mm (default 2;
     * 0 = off) or keep_ratio x its parent's at the joint (default 0.5; 0 = off),
     * with their ancestors.  Their joints are widened further (up to 6
     * times) and then the kept branch's first sections are thinned, over
     * two radii of arc length from the joint, by up to keep_radius_tolerance
     * (default 0.15 = 15 % of the radius); pairs still left there stay and
     * are reported (kept_pairs_left, a warning naming the branch). */
    double keep_radius_mm;
    double keep_ratio;
    double keep_radius_tolerance;
    int has_keep_point;
    double keep_point[3];
    double ring_scale;       /* the tiler's ring_scale to verify with (default 1) */
    /* Optional: the surface to verify instead of tt_tile at ring_scale (e.g.
     * tile + subdivide); it must set surface->face_segment.  NULL = tt_tile. */
    tt_status (*surface)(tt_context *ctx, const tt_tree *prepared, void *user, tt_mesh *surface);
    void *surface_user;
} tt_prepare_options;

void tt_prepare_options_default(tt_prepare_options *opt);

typedef struct tt_prepare_stats {
    size_t segments_in, segments_out;
    size_t sections_in, sections_out;   /* joint copies included */
    size_t duplicate_points;            /* consecutive identical points removed          */
    size_t zero_length_slabs;           /* slabs shorter than 1e-3 r: points merged       */
    size_t sharp_turns;                 /* 180-degree spikes (turn > 150 deg) removed      */
    size_t radius_jumps;                /* sections lowered to the radius-slope limit      */
    size_t smoothed_points;             /* points moved by the light smoothing            */
    size_t chains_joined;               /* single-child joints joined into one segment     */
    size_t child_sections_skipped;      /* input points dropped at joints (overlap)        */
    size_t joints_merged;               /* joints merged into their parent joint           */
    size_t short_leaves_removed;        /* leaves inside their joint's clearance, dropped  */
    size_t parallel_siblings;           /* children that started inside a sibling, moved    */
                                        /* to the joint where they leave it (paper §3)     */
    size_t bend_sections_added;         /* extra sections placed by the bend tolerance     */
    size_t crossing_sections_removed;   /* removed so consecutive sections do not cross    */
    size_t crossing_unresolved;         /* single slabs whose end sections still cross     */
    size_t verify_rounds;               /* verification rounds run                         */
    size_t joints_widened;              /* joint repairs made by verification              */
    size_t branches_removed;            /* subtrees verification removed (joint still folded) */
    size_t self_intersections_left;     /* face pairs the last verification found          */
    size_t self_intersections_foreign;  /* of them between branches meeting at no joint    */
                                        /* there (a precondition broken: not repaired)     */
    size_t branches_kept;               /* main vessels kept where removing them would have */
                                        /* ended pairs (keep_radius_mm, keep_ratio, seed)  */
    size_t kept_pairs_left;             /* of self_intersections_left, pairs at joints of  */
                                        /* kept main vessels (nothing else repaired them)  */
    size_t radii_lowered;               /* thinning steps on kept branches' first sections */
} tt_prepare_stats;

/* Slab pairs of `tree` (a tt_prepare input) that break the first           */
/* precondition above with this clearance (tt_prepare's, 1.25 by default)   */
/* and joint zone (4 joint radii); 0 = it meets it.  O(S^2) worst case:     */
/* for tests and diagnosis.  SIZE_MAX when out of memory.                   */
size_t tt_prepare_precondition_violations(tt_context *ctx, const tt_tree *tree, double clearance,
                                          double zone);

/* Prepare `in` into a new tree *out (caller destroys).  opt NULL = defaults,
 * stats may be NULL.  Repairs are also reported as warnings on ctx.
 * Refuses (TT_ERR_INVALID) options out of range, naming the option. */
tt_status tt_prepare(tt_context *ctx, const tt_tree *in, const tt_prepare_options *opt,
                     tt_tree **out, tt_prepare_stats *stats);

/* tt_prepare, and the tree a surface fit should fit to ("prepare for       */
/* topology, fit for geometry"): *fit_target (a new tree, caller destroys;  */
/* fit_target may be NULL) is the input after the per-point cleaning        */
/* (duplicates, zero-length slabs, 180-degree spikes, light smoothing, the  */
/* radius-slope limit), with every segment and the input's topology: not   */
/* down-sampled, no joint sections skipped, no joint widened, merged or    */
/* re-attached, no branch removed.  Its union of round cones is the user's  */
/* geometry; *out's differs at every joint (a child's first round cone runs */
/* from the joint centre at the parent's radius to its first kept section:  */
/* a bulge), so modules' tt_subdivide should be given *fit_target as its    */
/* tree.  Where preparation dropped a short leaf, merged joints or removed  */
/* a branch, the fitted wall takes the input's shape there (a leaf inside   */
/* its joint's clearance is a bump on the parent; a removed branch leaves  */
/* its mouth), within the fit's step limits and its guard against new      */
/* self-intersections.  Radii are not averaged beyond the light smoothing.  */
/* On failure both are NULL. */
tt_status tt_prepare_with_target(tt_context *ctx, const tt_tree *in,
                                 const tt_prepare_options *opt, tt_tree **out,
                                 tt_tree **fit_target, tt_prepare_stats *stats);

/* VMTK-style centerlines: `npaths` polylines, path k = points
 * [offsets[k], offsets[k+1]) of xyz (3 per point) and radius, each from the
 * common inlet to one outlet.  Paths share their common part point for
 * point or nearly: points of a later path within tolerance x radius of the
 * tree built so far follow it; the path leaves the tree at its first point
 * farther away, and the tree is split there (VMTK's branch extraction).
 * tolerance <= 0 means 0.5.  `name` is used in messages. */
tt_status tt_tree_from_paths(tt_context *ctx, const char *name, size_t npaths,
                             const size_t *offsets, const double *xyz, const double *radius,
                             double tolerance, tt_tree **out);

/* TubeTK / ITK spatial-object text (.tre): Tube objects with ID, ParentID,
 * NPoints and Points (x y z r ... per PointDim); child tubes are attached at
 * the nearest point of their parent tube.  Errors name the file and line. */
tt_status tt_tre_read(tt_context *ctx, const char *path, tt_tree **out);
tt_status tt_tre_parse(tt_context *ctx, const char *name, const char *data, size_t size,
                       tt_tree **out);

/* ------------------------------------------------------------------------ */
/* Mesh checker.                                                             */
/* ------------------------------------------------------------------------ */
/* The normal angle between two faces sharing an edge beyond which
 * tt_mesh_check counts the edge as a fold (tt_mesh_report.folds). */
#define TT_FOLD_ANGLE_DEG 90.0

typedef struct tt_check_options {
    int self_intersections; /* also run the triangle-triangle test (slower) */
} tt_check_options;

typedef struct tt_mesh_report {
    size_t vertices, faces, edges;
    size_t unused_vertices;      /* referenced by no face                    */
    size_t degenerate_faces;     /* repeated index or zero area              */
    size_t boundary_edges;       /* edges in exactly one face                */
    size_t nonmanifold_edges;    /* edges in three or more faces             */
    size_t misoriented_edges;    /* edges used twice in the same direction   */
    size_t nonmanifold_vertices; /* faces around a vertex are not one fan    */
    size_t boundary_loops;
    size_t components;           /* face-connected components               */
    long euler;                  /* V - E + F over used vertices             */
    size_t self_intersections;   /* intersecting face pairs (if requested): two
                                    faces meeting anywhere but at the vertices
                                    and edges they share (a fold of neighbours
                                    counts), quads split along the shorter
                                    diagonal (tt_mesh_triangulate's split) */
    size_t self_intersections_either_diagonal; /* the same with each quad
                                    tested with both of its splits (a quad's
                                    own two triangles folding count too): the
                                    count for any diagonals a reader chooses */
    int self_intersections_checked;
    size_t folds;                /* edges whose two faces' normals (Newell)
                                    differ by more than TT_FOLD_ANGLE_DEG: a
                                    crease, reported apart (not an intersection) */
    int manifold;                /* no nonmanifold edge/vertex, no degenerate */
    int oriented;                /* manifold and no misoriented edge          */
    int closed;                  /* oriented and no boundary edge             */
} tt_mesh_report;

tt_status tt_mesh_check(tt_context *ctx, const tt_mesh *mesh, const tt_check_options *opt,
                        tt_mesh_report *report);

/* Move every point of mesh to to[3 * point_count] without new
 * self-intersections (move_guarded.c): the points of faces that would meet
 * where they did not move half as far, up to six times; what still meets
 * stays where it was (*restored: those face pairs, may be NULL).  *held (may
 * be NULL): points that moved less than asked.  Topology is untouched. */
tt_status tt_mesh_move_guarded(tt_context *ctx, tt_mesh *mesh, const double *to,
                               size_t *restored, size_t *held);

/* ------------------------------------------------------------------------ */
/* Files.  Readers never modify their input; writers write to a temporary    */
/* name beside the target and rename it at the end, so a failure leaves no  */
/* partial file.                                                              */
/* ------------------------------------------------------------------------ */

/* Readers refuse coordinates and radii beyond +-1e6 mm (1 km): such values
 * are a unit error or garbage (an SWC "1e30"), and they would ruin the
 * precision of later geometry. */
#define TT_COORD_MAX_MM 1e6

/* SWC: "id type x y z radius parent" per line, '#' comments.  Errors name the
 * file and the line.  Several roots give several components.
 * ids: any int64 but -1, in any order (parents may follow children); parent -1
 * marks a root; a '#' anywhere starts a comment; LF or CRLF; the type column
 * must be an integer and is ignored.  Errors: TT_ERR_PARSE (fields missing,
 * not numeric or extra, binary data, empty file), TT_ERR_INVALID (radius not
 * > 0, values not finite or beyond TT_COORD_MAX_MM), TT_ERR_TOPOLOGY (missing
 * parent, duplicate id, self-parent, cycle), TT_ERR_LIMIT (more points than
 * TT_LIMIT_TREE_NODES; memory never grows beyond that). */
tt_status tt_swc_read(tt_context *ctx, const char *path, tt_tree **out);
/* The same from memory; `name` is used in messages. */
tt_status tt_swc_parse(tt_context *ctx, const char *name, const char *data, size_t size,
                       tt_tree **out);
/* Writes one SWC point per section (joint copies merged); header_comment
 * lines (may be NULL) are written after '# ' at the top.  Ids 1..N in segment
 * order, type 0, numbers in the shortest form that reads back exactly: a
 * tree read from SWC is read back identical (a tree built with single-child
 * joints comes back with those segments merged, as SWC cannot tell them). */
tt_status tt_swc_write(tt_context *ctx, const tt_tree *tree, const char *path,
                       const char *header_comment);

typedef struct tt_write_options {
    int ascii;          /* PLY: ascii instead of binary little-endian */
    int triangles;      /* write triangles even if the mesh has quads */
    const char *space;  /* "LPS" or "RAS" written as a comment; NULL = "LPS" */
    const char *comment;/* extra comment line, or NULL */
} tt_write_options;

/* By extension: .obj or .ply.  opt may be NULL (defaults).
 * Coordinates and normals are written in single precision (float32: 0.06 um
 * at 1 m, far below any CT resolution): binary PLY as float, OBJ and ascii
 * PLY as the shortest decimal that reads back as the same float.  PLY faces:
 * "property list uchar int vertex_indices".  Both formats carry a comment
 * "SPACE=LPS" (or opt->space), opt->comment and the tubetree version.
 * OBJ normals: "vn" lines and "f a//a ..." corners. */
tt_status tt_mesh_write(tt_context *ctx, const tt_mesh *mesh, const char *path,
                        const tt_write_options *opt);
/* Reads .obj or .ply (ascii or binary, polygons of 3 or 4 vertices).
 * Refuses files whose header declares more data than they hold.
 * OBJ: v, vn, f (a, a/b, a//c, a/b/c, negative = relative); vt, o, g, s,
 * usemtl, mtllib ignored; other statements ignored with one warning.
 * PLY: ascii, binary_little_endian, binary_big_endian; any scalar types for
 * x y z (nx ny nz read as normals), face list "vertex_indices" or
 * "vertex_index" with integer count and index types; other elements skipped.
 * Faces: all triangles or all quads are kept as they are; a file mixing
 * sizes, or with larger polygons, is fan-triangulated (with a warning).
 * Coordinates must be finite and within TT_COORD_MAX_MM. */
tt_status tt_mesh_read(tt_context *ctx, const char *path, tt_mesh *mesh);

/* Atomic output: tt_output_open creates "<path>.tmp-XXXXXX" and returns it as
 * a FILE* (void* here to keep <stdio.h> out); tt_output_commit closes and
 * renames it onto path; tt_output_abort closes and removes it. */
typedef struct tt_output {
    void *file;       /* FILE* */
    char *path;       /* final path  */
    char *tmp_path;   /* temporary path */
    tt_context *ctx;
} tt_output;
tt_status tt_output_open(tt_context *ctx, const char *path, tt_output *out);
tt_status tt_output_commit(tt_output *out);
void tt_output_abort(tt_output *out);
/* For writers that cannot take a FILE* (VTK, GDCM): a fresh temporary name
 * beside `path` (caller frees with tt_free) and a rename that reports errors. */
tt_status tt_temp_path(tt_context *ctx, const char *path, char **tmp_path);
tt_status tt_rename_into_place(tt_context *ctx, const char *tmp_path, const char *path);
/* Temporaries of dead runs: every output is built under a name that carries
 * its process id, "<path>.tmp-<pid>-XXXXXX" (directories, also ".<name>.tmp-"
 * and an old output moved aside, "<path>.old-<pid>-XXXXXX") or
 * "<stem>.tmp-<pid>-<n><ext>" (files).  A process killed by a signal or for
 * memory leaves its own behind; this removes those beside `path` whose
 * process is gone (an old output whose replacement never arrived is put
 * back at path instead).  tt_temp_path and tt_run call it for their target.
 * Returns the number of entries removed or restored. */
size_t tt_remove_stale_temps(const char *path);

/* Seconds on a monotonic clock (wall-clock time where none exists), for
 * durations only: subtract two readings.  The one clock of every floor. */
double tt_clock_seconds(void);

/* ------------------------------------------------------------------------ */
/* Example tree (mesher/src/example_tree.c): a small liver-portal-like tree  */
/* in LPS mm — 13 segments, a bifurcation, two trifurcations, radii 1–8 mm — */
/* for tests, examples and benchmarks.                                        */
/* ------------------------------------------------------------------------ */
tt_status tt_tree_example(tt_context *ctx, tt_tree **out);

/* ------------------------------------------------------------------------ */
/* Random trees (for tests, benchmarks, fuzzing) — mesher/src/random_tree.c */
/* A seeded generator with its own PRNG (splitmix64); the structure (which  */
/* segments, how many sections, which parent) depends only on the seed and  */
/* the options, on every platform; coordinates use only + - * / sqrt.       */
/* Grown from the roots (breadth- or depth-first) until exactly target_slabs.*/
/* ------------------------------------------------------------------------ */
typedef struct tt_random_tree_options {
    uint64_t seed;
    size_t target_slabs;            /* S of the tree, exactly (default 1000, >= roots) */
    size_t roots;                   /* separate trees, side by side (default 1)        */
    unsigned max_children;          /* a branching joint has 2..max_children (default 4, <= 64) */
    double leaf_probability;        /* a segment end without children (default 0.25)   */
    double chain_probability;       /* a joint with one child (default 0.1)            */
    double backward_probability;    /* a child leaving backwards; the first child (the
                                       continuation) a quarter as often (default 0.1) */
    double same_quadrant_probability; /* a child beside its previous sibling: several
                                         per quadrant, nearly parallel (default 0.15)  */
    double max_branch_angle_deg;    /* forward children: largest angle to the parent (default 75) */
    double curvature_deg;           /* largest turn per slab along a segment (default 8) */
    unsigned min_segment_slabs;     /* default 1 */
    unsigned max_segment_slabs;     /* default 12 (long curved segments: raise it)     */
    double one_slab_probability;    /* a segment of exactly one slab (default 0.1)     */
    double min_radius, max_radius;  /* mm (default 0.5, 6)                             */
    double step;                    /* slab length in radii (default 1.5)              */
    int depth_first;                /* grow depth-first: children stored right after
                                       their parent's subtree starts, as in an SWC file
                                       written depth-first (default 0: breadth-first) */
} tt_random_tree_options;

void tt_random_tree_options_default(tt_random_tree_options *opt);
/* A new tree (caller destroys).  TT_ERR_USAGE for inconsistent options. */
tt_status tt_tree_random(tt_context *ctx, const tt_random_tree_options *opt, tt_tree **out);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_MESHER_H */
