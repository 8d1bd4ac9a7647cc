/* Private to extraction/: the pieces of vessel extraction (lumen.c,
 * thinning.c, skeleton.c, radii.c, extract.c) and their small shared types. */
#ifndef TT_EXTRACT_INTERNAL_H
#define TT_EXTRACT_INTERNAL_H

#include "tubetree/extraction.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* A working box of the volume: dim voxels starting at voxel lo[] of the
 * volume; geometry as in tt_volume. */
typedef struct tt_grid_ {
    size_t dim[3];
    double origin[3], spacing[3], direction[9];
} tt_grid_;

/* Geometry equal within TT_GEOMETRY_TOL_ (relative) is equal: the working
 * grid's spacings that agree to 10 ppm take their common mean (a DICOM series
 * whose slice step is 1.500003 mm from rounded positions is the isotropic
 * 1.5 mm grid of its NIfTI twin), and counts derived from a ratio of lengths
 * (a window of soft_mm in steps of half a voxel, a box of half_mm in voxels)
 * round as if the ratio were exact when it is within the same tolerance of
 * a whole number, so a few ppm never flip them. */
#define TT_GEOMETRY_TOL_ 1e-5
static inline double tt_ceil_tol_(double x)
{
    double r = floor(x + 0.5);
    return fabs(x - r) <= TT_GEOMETRY_TOL_ * fmax(1.0, fabs(x)) ? r : ceil(x);
}
void tt_grid_snap_spacing_(double spacing[3]);

static inline size_t tt_grid_count_(const tt_grid_ *g) { return g->dim[0] * g->dim[1] * g->dim[2]; }
static inline size_t tt_grid_index_(const tt_grid_ *g, size_t i, size_t j, size_t k)
{
    return i + g->dim[0] * (j + g->dim[1] * k);
}
/* The face neighbours (6-connectivity) of voxel i inside the grid: writes up
 * to 6 indices to nb and returns how many. */
static inline int tt_grid_neighbours6_(const tt_grid_ *g, size_t i, size_t nb[6])
{
    const size_t nx = g->dim[0], ny = g->dim[1], nxy = nx * ny;
    const size_t x = i % nx, y = (i / nx) % ny, z = i / nxy;
    int k = 0;
    if (x > 0) nb[k++] = i - 1;
    if (x + 1 < nx) nb[k++] = i + 1;
    if (y > 0) nb[k++] = i - nx;
    if (y + 1 < ny) nb[k++] = i + nx;
    if (z > 0) nb[k++] = i - nxy;
    if (z + 1 < g->dim[2]) nb[k++] = i + nxy;
    return k;
}

void tt_grid_to_lps_(const tt_grid_ *g, const double ijk[3], double lps[3]);
/* 0 when the direction is singular. */
int tt_grid_from_lps_(const tt_grid_ *g, const double lps[3], double ijk[3]);
/* Trilinear sample at a continuous index; `outside` beyond the border centres. */
float tt_grid_sample_(const tt_grid_ *g, const float *f, const double ijk[3], float outside);
double tt_now_(void);

/* thinning.c: p's 3x3x3 neighbourhood as bits i = (dx+1) + 3(dy+1) + 9(dz+1). */
int tt_thin_is_simple_(uint32_t neighbourhood);

/* skeleton.c: rooted branches over skeleton voxels.  Branch b holds voxel
 * indices vox[first[b] .. first[b]+count[b]-1]; a child's first voxel is its
 * parent's last (the joint).  Branches are in parent-before-child order. */
typedef struct tt_branches_ {
    size_t nbranch, nvox;
    int32_t *parent;
    int32_t *tree;
    size_t *first, *count;
    size_t *vox;
    size_t spurs_pruned, cycles_broken, trees;
} tt_branches_;

/* Trees kept when max_trees is 0 (every tree above the size floor) */
#define TT_MAX_TREES_ 16
/* ... whose centerline is at least this many (smallest) voxel steps long */
#define TT_TREE_FLOOR_VOXELS_ 20.0

typedef struct tt_skeleton_params_ {
    double spur_factor, min_branch_mm;
    size_t max_trees;
    int has_root;
    double root_ijk[3]; /* root of the first tree near here */
} tt_skeleton_params_;

/* dist = distance to the lumen boundary (mm) per voxel of g. */
tt_status tt_skeleton_branches_(tt_context *ctx, const tt_grid_ *g, const uint8_t *skel,
                                const float *dist, const tt_skeleton_params_ *p,
                                tt_branches_ *out);
void tt_branches_free_(tt_context *ctx, tt_branches_ *b);

/* cross_section.c: t = the unit tangent, e1, e2 = unit vectors spanning the
 * plane normal to it (computed as well when the tangent has no length, then
 * 0 is returned and they are not usable); the median of v[n] (sorts v); the
 * qsort order of doubles, ascending. */
int tt_section_plane_(const double tangent[3], double t[3], double e1[3], double e2[3]);
double tt_median_(double *v, size_t n);
int tt_cmp_double_(const void *a, const void *b);

/* Distance between two points. */
static inline double tt_dist3_(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* outer_wall.c: the outer wall around a lumen inside a layer of poorly
 * enhanced blood or thrombus, found on the volume's HU. */
typedef struct tt_outer_wall_ {
    const tt_grid_ *g;      /* the whole volume's grid                        */
    const float *hu;        /* its voxels (HU)                                */
    float lumen_hu;         /* the lumen's boundary level                     */
    float fat_hu;           /* fat, lung, air: below this, outside the vessel */
    float bone_hu;          /* bone and calcium above this stop a ray         */
    float soft_hu;          /* soft tissue (oesophagus, heart, muscle) below  */
    double soft_mm;         /* this for this long (mm) ends the vessel         */
    double layer_max_rel;   /* the layer's peak above soft_hu is below this x
                               the lumen's                                    */
    double thick_min_vox;   /* the layer must exceed this many voxels ...     */
    double thick_min_rel;   /* ... and this x the lumen radius                */
    size_t sections;        /* out: sections given the outer radius (added)   */
} tt_outer_wall_;
/* One branch's centres p[n] (mm in box: ijk * spacing) and lumen radii r[n]
 * from index k0 on (k0 = 1: p[0] is the joint, its parent's).  Where the
 * outer contour is there, the radius becomes its radius and the centre its
 * centre (in place).  head: what the parent's last sections said (its
 * tail; NULL for a root), tail: what this branch's last sections said,
 * the last first (for its children); parent_shift, last_shift: how far
 * the parent's last and this branch's last centre moved (LPS mm; the
 * shift eases off along the child). */
#define TT_OUTER_WINDOW_ 2
tt_status tt_outer_wall_branch_(tt_context *ctx, tt_outer_wall_ *w, const tt_grid_ *box,
                                double (*p)[3], double *r, size_t n, size_t k0,
                                const uint8_t head[TT_OUTER_WINDOW_],
                                uint8_t tail[TT_OUTER_WINDOW_], const double parent_shift[3],
                                double last_shift[3]);

/* lumen_neck.c: neighbours that touch the seed's vessel through a waist
 * much narrower than either (a vein alongside, an organ met side-on) leave
 * the lumen; voxels updated, cut_voxels and necks (pieces cut) reported. */
tt_status tt_lumen_cut_necks_(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen,
                              const size_t *seeds, size_t nseeds, int threads, size_t *voxels,
                              size_t *cut_voxels, size_t *necks);

/* radii.c: sub-voxel centres and radii along the branches on the field f
 * whose boundary is f = level (f > level inside), appended to `tree` (LPS).
 * half_max: each section's boundary is its own half maximum (between its
 * peak and its local background; MR and unknown units), else `level`.
 * outer (may be NULL): the outer wall where there is one (outer_wall.c). */
tt_status tt_branches_to_tree_(tt_context *ctx, const tt_grid_ *g, const tt_branches_ *b,
                               const float *dist, const float *f, float level, int half_max,
                               tt_outer_wall_ *outer, tt_tree *tree);

/* tree_clean.c: the tracked tree `in` cleaned (free-end tips inside their
 * path, radii by a running median over about a diameter, leaves inside the
 * rest of the tree's tubes, one-child joints joined), appended to `out`.
 * hmin: the finest voxel spacing (mm). */
typedef struct tt_clean_stats_ {
    size_t chains_joined;    /* one-child joints joined                     */
    size_t sections_trimmed; /* free-end sections inside their own path     */
    size_t leaves_swallowed; /* leaves inside the other tubes, removed      */
    size_t radii_changed;    /* sections whose radius the median changed    */
    size_t roots_remeasured; /* a child's root sections inside its parent's
                                tubes given the child's own radius       */
} tt_clean_stats_;
tt_status tt_tree_clean_(tt_context *ctx, const tt_tree *in, double hmin, tt_tree *out,
                         tt_clean_stats_ *stats);

/* smooth.c: Gaussian of sigma_mm in place. */
tt_status tt_smooth_(tt_context *ctx, const tt_grid_ *g, float *f, double sigma_mm);

/* lumen.c */
typedef struct tt_lumen_params_ {
    float low, high;      /* HU window of the lumen                       */
    size_t seed;          /* voxel index in g                             */
    double max_radius_mm; /* front guard: fronts wider than 8 cross-sections of
                             this radius are not grown further; 0 = off  */
} tt_lumen_params_;
/* Region growing from the seed over low <= f <= high (6-connected), with
 * voxels near bone (> high) excluded and a front-width leak guard.  lumen is
 * g-sized, set to 0/1.  *leaks = number of stopped fronts. */
tt_status tt_lumen_grow_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_lumen_params_ *p, uint8_t *lumen, size_t *voxels, int *leaks);
/* state[i] = 0 where growth may go (low <= f <= high, not within one voxel
 * of f > high), else 2. */
void tt_lumen_blocked_(const tt_grid_ *g, const float *f, float low, float high, uint8_t *state);
/* Keep only the 6-connected component of mask holding seed (all 0 if the
 * seed is outside); *voxels = its size. */
tt_status tt_lumen_keep_component_(tt_context *ctx, const tt_grid_ *g, uint8_t *mask, size_t seed,
                                   size_t *voxels);
/* The same for several seeds: the union of the components holding any of
 * seeds[0..nseeds) (seeds outside the mask hold none). */
tt_status tt_lumen_keep_components_(tt_context *ctx, const tt_grid_ *g, uint8_t *mask,
                                    const size_t *seeds, size_t nseeds, size_t *voxels);
/* Fill cavities (background components not touching the box border). */
tt_status tt_lumen_fill_holes_(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen);
/* Otsu threshold of the values in [lo, hi] (256 bins). */
float tt_otsu_(const float *f, size_t n, float lo, float hi);

/* intensity.c: what the volume is and the statistics the band is learnt from. */
typedef struct tt_intensity_ {
    int modality;          /* TT_MODALITY_CT, _MR or _UNKNOWN (not HU)           */
    char why[160];         /* the evidence, for the message and the report        */
    float p001, p01, p50, p99, p999; /* quantiles of the (sampled) volume         */
    double air_share, fat_share, water_share, negative_share;
    float body_median, body_spread; /* above the dark background: median, 1.48 MAD */
    float tube_floor;      /* other units: where the bright-tube population starts */
    float tube_median;     /* ... and its median                                  */
    double tube_share;     /* ... and its share of the volume                     */
    double gamma;          /* vesselness gamma in the volume's units              */
} tt_intensity_;
/* forced: TT_MODALITY_CT/MR, else decided from dicom_modality (may be NULL or
 * "") and the values. */
tt_status tt_intensity_classify_(tt_context *ctx, const float *f, size_t n,
                                 const char *dicom_modality, int forced, tt_intensity_ *m);
/* Median of the 3x3x3 box around voxel i. */
float tt_neighbourhood_median_(const tt_grid_ *g, const float *f, size_t i);
/* The box of half-size half_mm around seed: Otsu's level of its values in
 * [lo, hi] and the median of those below the level (the surroundings). */
tt_status tt_surroundings_(tt_context *ctx, const tt_grid_ *g, const float *f, size_t seed,
                           double half_mm, float lo, float hi, float *level, float *below);
/* Median of the values in [lo, hi); NAN if none. */
float tt_median_in_(const float *f, size_t n, float lo, float hi);
/* The lumen's quartiles (q[1] the median), and the share of its outer shell
 * next to a voxel above top (bone; 0 when top is not finite). */
void tt_lumen_values_(const tt_grid_ *g, const float *f, const uint8_t *lumen, float top,
                      float q[3], double *shell_bone);
/* "air", "fat" or "soft tissue or unenhanced blood" for a CT value below the floor. */
const char *tt_tissue_name_(float hu);

/* seed.c: the automatic seed (see there); SIZE_MAX when there is none.
 * exclude (g-sized or NULL): voxels of refused candidates. */
size_t tt_seed_tubular_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                        float high, double gamma, const uint8_t *exclude,
                        const tt_extract_options *o, tt_extract_stats *stats, tt_status *st);
/* Up to max automatic seeds, one per bright tubular cluster, the best
 * (largest objectness x scale^2 sum) first, with their scores; the count. */
size_t tt_seed_tubular_list_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                             float high, double gamma, const tt_extract_options *o,
                             tt_extract_stats *stats, size_t *seeds, double *scores, size_t max,
                             tt_status *st);
/* more_trees.c: the automatic lumen's unconnected fellow trees, added to
 * lumen (their seeds appended to seeds, up to max_seeds or --max-trees). */
tt_status tt_more_trees_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_intensity_ *im, const tt_extract_options *o, float low,
                         float high, uint8_t *lumen, size_t *voxels, size_t *seeds,
                         size_t *nseeds, size_t max_seeds, tt_extract_stats *stats);
size_t tt_seed_largest_component_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                                  float high, size_t *size);

/* lumen_band.c: the seed, the band and the grown lumen (g-sized), or a
 * refusal (TT_ERR_NOT_FOUND with the message). */
typedef struct tt_band_ {
    size_t seed;        /* voxel of g growth started from                  */
    int tube_root;      /* the automatic seed in the widest tube             */
    float low, grow_low, high; /* boundary level, growth level, bone above   */
} tt_band_;
tt_status tt_lumen_find_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_extract_options *o, const tt_intensity_ *im, uint8_t *lumen,
                         size_t *core, tt_band_ *b, tt_extract_stats *stats);

/* plausible.c: warnings (tt_warn, counted in stats->warnings) for a result
 * that is not plausible; TT_ERR_NOT_FOUND when an automatic run's tree is no
 * vessel tree (mostly unresolved wires whose tubes hold little of the lumen). */
tt_status tt_extract_plausibility_(tt_context *ctx, const tt_grid_ *g, const tt_tree *tree,
                                   const tt_extract_options *o, double volume_voxels,
                                   tt_extract_stats *stats);

/* mask_wall.c: a tree from a mask reaches the mask's ends.  Each free end
 * (a leaf, a root with one child) goes on along its direction while the
 * centre stays inside the mask, at most 1.5 r + 2 voxels (thinning stops
 * about a radius short of a tube's end or of the grid's border); *tree is
 * replaced when an end moved, *extended counts them. */
tt_status tt_mask_extend_ends_(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                               tt_tree **tree, size_t *extended);

#endif
