/*
 * tubetree extraction — the second floor: CT volumes and vessel tracking.
 * Includes the mesher floor (it produces a tt_tree).  Same conventions as
 * mesher.h: tt_status returns, messages in the context, LPS millimetres.
 */
#ifndef TUBETREE_EXTRACTION_H
#define TUBETREE_EXTRACTION_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* tt_volume: voxels plus geometry in LPS mm, geometry arguments in the     */
/* order (dim, origin, spacing, direction).                                  */
/* Voxel (i,j,k) is at origin + direction * (spacing .* (i,j,k)), with       */
/* direction[3*r + c] = row r, column c; column c is the LPS direction of    */
/* index axis c.  data[i + dim[0]*(j + dim[1]*k)], values in HU for CT.      */
/* ------------------------------------------------------------------------ */
typedef struct tt_volume_meta tt_volume_meta; /* DICOM identity, see below */

typedef struct tt_volume {
    size_t dim[3];
    double origin[3];
    double spacing[3];
    double direction[9];
    float *data;
    tt_volume_meta *meta; /* source identity (tt_volume_read), or NULL     */
    tt_context *ctx_;     /* allocator owner; private */
} tt_volume;

/* ---- Volumes (extraction/src/volume.c) ---------------------------------- */
/* A zeroed struct; tt_volume_free accepts it. */
void tt_volume_init(tt_volume *vol);
/* Allocate a zero-filled volume (previous content is freed).  direction NULL
 * = identity, origin NULL = 0.  Fails with TT_ERR_LIMIT (before allocating)
 * when dim[0]*dim[1]*dim[2] exceeds tt_context_limit(ctx, TT_LIMIT_VOXELS),
 * TT_ERR_INVALID for a zero dimension, spacing <= 0 or a singular direction. */
tt_status tt_volume_alloc(tt_context *ctx, tt_volume *vol, const size_t dim[3],
                          const double origin[3], const double spacing[3],
                          const double direction[9]);
/* Frees data and meta; leaves a zeroed struct. */
void tt_volume_free(tt_volume *vol);
/* Deep copy (meta included) into an initialised dst. */
tt_status tt_volume_copy(tt_context *ctx, const tt_volume *src, tt_volume *dst);
size_t tt_volume_voxel_count(const tt_volume *vol);
/* Continuous index (i,j,k) <-> LPS mm.  lps_to_index returns 0 when the
 * direction matrix is singular (out untouched), else 1. */
void tt_volume_index_to_lps(const tt_volume *vol, const double ijk[3], double lps[3]);
int tt_volume_lps_to_index(const tt_volume *vol, const double lps[3], double ijk[3]);
/* Trilinear sample at a continuous index; `outside` beyond the voxel centres
 * of the border (no extrapolation). */
float tt_volume_sample(const tt_volume *vol, const double ijk[3], float outside);
float tt_volume_sample_lps(const tt_volume *vol, const double lps[3], float outside);
/* Value of voxel (i,j,k), no bounds check. */
#define TT_VOXEL(vol, i, j, k) \
    ((vol)->data[(size_t)(i) + (vol)->dim[0] * ((size_t)(j) + (vol)->dim[1] * (size_t)(k))])

/* Where a volume came from (DICOM identity for derived objects such as a   */
/* Surface Segmentation).  Strings are NUL-terminated, "" when absent.       */
#define TT_UID_SIZE 65 /* a DICOM UI value (64) + NUL */
struct tt_volume_meta {
    char modality[17];
    char patient_name[325], patient_id[65], patient_birth_date[9], patient_sex[17];
    char study_uid[TT_UID_SIZE], series_uid[TT_UID_SIZE], frame_of_reference_uid[TT_UID_SIZE];
    char study_date[9], study_time[17], study_description[65], study_id[17];
    char series_description[65], series_number[13], manufacturer[65];
    char sop_class_uid[TT_UID_SIZE];
    /* SOP Instance UIDs of the source slices in slice order (k = 0 first):
     * sop_instance_uids + TT_UID_SIZE * s; count 0 for non-DICOM input. */
    size_t instance_count;
    char *sop_instance_uids;
    double rescale_slope, rescale_intercept; /* of the first slice (1, 0 if none) */
    int rescale_varies;                      /* slices had different rescales */
    double gantry_tilt_deg;                  /* (0018,1120), 0 if absent */
    int resampled;        /* the voxels were resampled onto a regular grid */
    size_t source_slices; /* slices (or frames) read */
    char *source_path;    /* the file or directory read */
    char *notes;          /* "; "-separated: series choice, resampling, repairs */
    tt_context *ctx_;     /* allocator owner; private */
};
tt_status tt_volume_meta_create(tt_context *ctx, tt_volume_meta **out);
tt_status tt_volume_meta_copy(tt_context *ctx, const tt_volume_meta *src, tt_volume_meta **out);
/* Append a note (also used for warnings that belong to the volume). */
tt_status tt_volume_meta_note(tt_volume_meta *meta, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void tt_volume_meta_free(tt_volume_meta *meta); /* accepts NULL */

/* ---- Reading and writing volumes (read.c, dicom_series.c, itk_io.cxx) --- */
typedef struct tt_read_options {
    const char *series_uid;   /* take this SeriesInstanceUID; NULL = the CT series
                                 with the most slices */
    int any_modality;         /* accept non-CT series (default 0: refused) */
    int allow_single_slice;   /* accept a one-slice volume (default 0: refused) */
    int refuse_irregular;     /* refuse uneven/tilted/gapped series instead of
                                 resampling them (default 0: resample + warning) */
} tt_read_options;
void tt_read_options_default(tt_read_options *opt);

/* Read a CT volume: a DICOM directory (its subfolders included, up to 8
 * levels), one DICOM file (= its series), or a .nii, .nii.gz, .nrrd, .nhdr,
 * .mha or .mhd file.  Values in HU for CT, geometry in LPS mm.  Several
 * series: the one taken is named by a warning and in meta->notes.  Irregular
 * series (uneven steps, a missing slice, identical duplicates, gantry tilt)
 * are resampled in physical space onto a regular grid, with a warning; gaps
 * of several missing slices, different images at one position, mixed sizes,
 * truncated files and single slices are refused with a message naming the
 * file.  `out` must be initialised (left untouched on failure); opt may be NULL. */
tt_status tt_volume_read(tt_context *ctx, const char *path, const tt_read_options *opt,
                         tt_volume *out);
/* ---- Third-party readers in a child process (isolate.c) --------------- */
/* With isolation enabled, tt_volume_read (ITK/GDCM) and the VTK readers of
 * the modules floor (VMTK centerlines, .vtp/.vtk/.stl meshes) run in a
 * forked child that hands its result back through an anonymous memory file.
 * A crash, abort or signal of the reader, a read longer than `seconds` or
 * one that exhausts `memory_bytes` of address space (RLIMIT_AS in the child)
 * ends with TT_ERR_PARSE and a message naming the file; the caller's
 * process and outputs are untouched.  Off by default: hosts that embed the
 * library read in-process.  The setting is process-wide (fork is a decision
 * of the whole program, unsafe in a multithreaded host); set it once at
 * start, before any thread, as the command line does.  NULL = off. */
typedef struct tt_isolation {
    int enabled;
    double seconds;        /* wall-clock limit of one read; 0 = none */
    uint64_t memory_bytes; /* the child's address-space limit; 0 = the machine's memory */
} tt_isolation;
void tt_isolation_set(const tt_isolation *iso);
void tt_isolation_get(tt_isolation *out);
/* Private to the library's readers: run(ctx, arg, fd) in the child writes
 * the result to fd; load(ctx, arg, fd) in the parent reads it back.
 * reader/format name them in messages ("VTK", "VTK XML"). */
typedef tt_status (*tt_isolated_fn_)(tt_context *ctx, void *arg, int fd);
int tt_isolated_enabled_(void);
tt_status tt_isolated_(tt_context *ctx, const char *path, const char *reader, const char *format,
                       tt_isolated_fn_ run, tt_isolated_fn_ load, void *arg);
tt_status tt_fd_write_(tt_context *ctx, int fd, const void *p, size_t n);
tt_status tt_fd_read_(tt_context *ctx, int fd, void *p, size_t n);
/* A mesh through fd (points, faces, normals when present): what a reader
 * child sends and its parent reads back into *out (freed on failure). */
tt_status tt_fd_write_mesh_(tt_context *ctx, int fd, const tt_mesh *m);
tt_status tt_fd_read_mesh_(tt_context *ctx, int fd, const char *path, tt_mesh *out);

/* Write .nii, .nii.gz, .nrrd, .nhdr, .mha or .mhd (float32), atomically. */
tt_status tt_volume_write(tt_context *ctx, const tt_volume *vol, const char *path);
/* Write a label map: labels[dim[0]*dim[1]*dim[2]] (uint8, voxel order as
 * data) on the grid of `grid` (its geometry; grid->data is not read), as
 * an unsigned 8-bit .nii, .nii.gz, .nrrd, .nhdr, .mha or .mhd, atomically. */
tt_status tt_labelmap_write(tt_context *ctx, const tt_volume *grid, const uint8_t *labels,
                            const char *path);

typedef struct tt_dicom_write_options {
    uint64_t uid_seed;           /* reproducible UIDs from this seed when reproducible */
    int reproducible;            /* 1: UIDs (and dates) derived from uid_seed */
    const char *patient_name;    /* NULL = "Phantom^TubeTree" */
    const char *patient_id;      /* NULL = "TT-PHANTOM" */
    const char *series_description; /* NULL = "tubetree volume" */
    const char *modality;        /* NULL = "CT" */
    int overwrite;               /* replace the IM*.dcm files of an earlier write in dir */
} tt_dicom_write_options;
void tt_dicom_write_options_default(tt_dicom_write_options *opt);
/* A UID "2.25.<decimal>" derived from (seed, what, index): the same inputs
 * give the same UID (reproducible outputs), different ones differ. */
void tt_dicom_uid(uint64_t seed, const char *what, uint64_t index, char uid[TT_UID_SIZE]);
/* A seed for UIDs that differ between runs (time, process, counter). */
uint64_t tt_dicom_uid_seed_random(void);
/* Write `vol` as a CT series into directory `dir` (created if absent; else it
 * must be empty, or hold only IM*.dcm files and opt->overwrite): one file per
 * slice "IM0001.dcm"..., int16 with rescale slope/intercept chosen to cover
 * the value range, IPP/IOP from the geometry (oblique allowed), one Frame of
 * Reference.  Each file is written to a temporary name and renamed.
 * *written (may be NULL) receives the identity written (UIDs of the slices
 * in slice order); free it with tt_volume_meta_free. */
tt_status tt_volume_write_dicom(tt_context *ctx, const tt_volume *vol, const char *dir,
                                const tt_dicom_write_options *opt, tt_volume_meta **written);

/* ---- Phantom with known truth (extraction/src/phantom.c) ---------------- */
typedef struct tt_phantom_options {
    uint64_t seed;           /* tree shape and noise (default 1) */
    size_t dim[3];           /* voxels (default 160 x 160 x 128) */
    double spacing[3];       /* mm (default 0.8 isotropic) */
    double direction[9];     /* index axes in LPS (default identity); the volume
                                is centred on LPS (0,0,0) */
    double noise_sigma;      /* HU (default 20) */
    double vessel_hu;        /* default 350 */
    double tissue_hu;        /* default 60 */
    double blur_mm;          /* Gaussian sigma of the scanner's blur (default 0.5 mm) */
    int bone;                /* add a bright non-tubular distractor (default 1) */
    double bone_hu;          /* default 1000 */
    double r_max, r_min;     /* root and smallest radii, mm (default 8 and 0.5) */
    size_t max_segments;     /* cap on segments (default 80) */
    int kind;                /* tt_phantom_kind (default TT_PHANTOM_CTA); set it
                                with tt_phantom_options_kind */
    double bias;             /* MR: amplitude of the smooth bias field (0.3) */
    double fat_value;        /* MR: bright (TOF-like) fat outside the tree's
                                ball (0 = none) */
    int vein;                /* 1: a straight vein of the root's radius and
                                0.95 of the vessel's value touching the root
                                segment along its length (not in the truth:
                                a neighbour the lumen must not leak into);
                                default 0 */
} tt_phantom_options;
void tt_phantom_options_default(tt_phantom_options *opt);
/* What the phantom's voxels are like. */
typedef enum tt_phantom_kind {
    TT_PHANTOM_CTA = 0,     /* contrast CT: vessels 350 HU in tissue 60, bone 1000 */
    TT_PHANTOM_CT_PLAIN = 1, /* CT without contrast: vessels 40 HU in tissue 55   */
    TT_PHANTOM_MR = 2,      /* MR angiogram: arbitrary units, nothing negative, no
                               air; lumen 900 in tissue 200, dark bone, a smooth
                               bias field (+-30 %), bright fat (TOF) at 700 in a
                               3 mm shell outside the tree's ball */
    TT_PHANTOM_SPLIT = 3    /* contrast CT whose tree is split into unconnected
                               trees: two of the root's children are occluded
                               (a 4 mm tissue gap across the lumen half-way
                               along them), as past a stenosis */
} tt_phantom_kind;
/* Set opt's kind and its intensities (vessel, tissue, bone, noise scaled). */
void tt_phantom_options_kind(tt_phantom_options *opt, int kind);
/* An oblique direction matrix: rotation by the angles (degrees) about L, P, S. */
void tt_phantom_oblique_direction(double rx_deg, double ry_deg, double rz_deg,
                                  double direction[9]);
/* A liver-like portal tree (LPS mm, fits in the ball inscribed in the
 * volume the same options describe): the root trifurcates, further joints
 * bifurcate; radii from r_max down to r_min.  Deterministic in opt->seed. */
tt_status tt_phantom_tree(tt_context *ctx, const tt_phantom_options *opt, tt_tree **out);
/* Voxelize the tree's round-cone union with partial volume, blur, noise and
 * the bone distractor into `out` (initialised).  Deterministic. */
tt_status tt_phantom_volume(tt_context *ctx, const tt_phantom_options *opt,
                            const tt_tree *tree, tt_volume *out);
/* The distractor's box (LPS, axis-aligned, rounded edges): returns 0 when
 * opt->bone is 0. */
int tt_phantom_bone_box(const tt_phantom_options *opt, double center[3], double half[3]);

/* ------------------------------------------------------------------------ */
/* Vessel extraction: CT volume -> centerline tree with radii (extract.c).   */
/* Lumen by region growing on HU (hysteresis) with bone and leak guards,    */
/* 3-D thinning, skeleton graph -> tree (spurs pruned relative to the local */
/* radius, cycles broken by a maximum-radius spanning tree), sub-voxel       */
/* centres and radii, then the tree cleaned: free-end tips inside their own */
/* path dropped, radii a running median over one local radius of arc length */
/* (through joints along the widest child), leaves lying inside the other   */
/* tubes (wall spurs, a dissection's second channel) removed, one-child     */
/* joints joined.  The tree is in LPS mm; its root is at the seed, or at    */
/* the widest end.                                                           */
/* ------------------------------------------------------------------------ */
/* What the voxel values are: HU (CT) or arbitrary units (MR and other). */
typedef enum tt_modality {
    TT_MODALITY_AUTO = 0,   /* from the DICOM modality, else from the values */
    TT_MODALITY_CT = 1,
    TT_MODALITY_MR = 2,
    TT_MODALITY_UNKNOWN = 3 /* decided only: no modality says MR and the values
                               are not HU (no air, nothing negative); the band
                               is learnt from the data as for MR */
} tt_modality;
/* Default floor of a CT vessel's enhancement (median HU of its lumen). */
#define TT_ENHANCEMENT_FLOOR_HU 150.0

typedef struct tt_extract_options {
    double radius_min_mm, radius_max_mm; /* vessel radii (default 0.5, 20 mm):
                                            the vesselness scales; lumen deeper
                                            than radius_max is a chamber or
                                            organ and is cut away; a front
                                            piece wider than 3 such cross-
                                            sections stops growing            */
    int has_seed;                        /* 1: grow from seed[] (LPS mm)          */
    double seed[3];
    /* Lumen HU window.  NAN (default) = automatic: low = Otsu's level of the
     * seed's neighbourhood (the boundary where radii are measured; growth
     * goes half-way lower unless that leaks), high = max(700, vessel at the
     * seed + 300): brighter voxels and their neighbours are bone and block
     * growth.  A given low is used for both. */
    double lumen_low_hu, lumen_high_hu;
    int use_vesselness;       /* automatic seed at the most tubular bright
                                 structure (Hessian objectness; default 1);
                                 0 = the largest bright component           */
    int has_roi;              /* 1: work only inside the LPS box roi_min..roi_max */
    double roi_min[3], roi_max[3];
    double spur_factor;       /* a leaf branch shorter than spur_factor * the
                                 radius at its junction, or whose tip stays in
                                 the junction's inscribed balls, is a spur
                                 (default 2)                                   */
    double min_branch_mm;     /* leaf branches shorter than this go (default 0:
                                 3 voxels)                                      */
    size_t max_trees;         /* keep this many largest trees (default 0: every
                                 tree, unconnected ones too, whose centerline
                                 is >= 20 voxels long, up to 16)              */
    double close_mm;          /* closing radius (mm) bridging thin dark gaps in
                                 the lumen, e.g. a dissection flap (default 0 =
                                 off: it can merge vessels that run close)     */
    int threads;              /* for the ITK filters (0 = 2)                  */
    double widening_factor;   /* where the lumen along a branch (pieces ~2
                                 radii long, median radius) gets wider than
                                 this x the narrowest piece back to the root
                                 and than the widest, it has leaked through a
                                 neck (valve, contact) into a chamber or a
                                 neighbour: the branch ends there and its
                                 subtree goes (default 1.6; 0 = off)         */
    int cut_necks;            /* 1 (default): a neighbour that touches the
                                 vessel through a waist narrower than 0.6 of
                                 both (a vein alongside) leaves the lumen; on
                                 a CT with outer_wall it is not cut (a
                                 dissection's channels meet the same way) */
    int outer_wall;           /* 1 (default): where the lumen lies inside a
                                 thick layer of poorly enhanced blood above
                                 soft tissue's HU (a dissection's false
                                 lumen) bounded by soft tissue, fat, lung or
                                 bone, the radius and centre are the outer
                                 wall's (the clinical, wall-to-wall
                                 diameter); 0: the lumen's.  Thrombus at soft
                                 tissue's HU is not told from its
                                 neighbours: the lumen's radius stays      */
    int modality;             /* tt_modality (default AUTO): CT gets the HU rules
                                 (bone blocked, enhancement floor); MR and
                                 other units a band learnt from the data   */
    double enhancement_floor_hu; /* CT without a given band: a vessel whose
                                 lumen's median is below this (default 150
                                 HU) is refused: no arterial contrast       */
} tt_extract_options;

void tt_extract_options_default(tt_extract_options *opt);

typedef struct tt_extract_stats {
    double seconds_total;
    double seconds_smooth, seconds_vesselness, seconds_lumen, seconds_distance;
    double seconds_thinning, seconds_graph, seconds_centerline;
    size_t roi_voxels;        /* voxels of the working box                    */
    size_t lumen_voxels, skeleton_voxels;
    size_t branches;          /* segments of the output tree                  */
    size_t spurs_pruned, cycles_broken, trees;
    int leak_stopped;         /* the lower growth level leaked and was dropped */
    size_t widening_pruned;   /* branches removed by widening_factor          */
    size_t wide_removed;      /* lumen voxels of blobs wider than radius_max  */
    size_t necks_cut;         /* neighbours cut off at a narrow waist (a vein
                                 or organ touching the vessel: leaks)         */
    size_t neck_voxels_cut;   /* ... and the lumen voxels they held           */
    size_t outer_wall_sections; /* sections given the outer wall's radius    */
    size_t leaves_swallowed;  /* leaves lying inside the other tubes (spurs,
                                 duplicate channels), removed after the radii */
    size_t roots_remeasured;  /* side branches' root sections inside their
                                 parent's tubes, given the branch's own radius */
    double seed_used[3];      /* LPS mm                                        */
    double low_hu, high_hu;   /* the lumen window used (volume units)          */
    int modality;             /* TT_MODALITY_CT, _MR or _UNKNOWN: as decided   */
    char modality_why[160];   /* the evidence ("the DICOM modality CT", ...)   */
    double vessel_value;      /* median of the lumen (HU for CT): enhancement  */
    double vessel_spread;     /* interquartile range of the lumen's values     */
    double tissue_value;      /* median of the vessel's surroundings           */
    double bone_shell;        /* share of the lumen's shell next to bone       */
    size_t candidates_refused; /* automatic candidates refused (bone, no contrast) */
    size_t warnings;          /* implausible results warned about (tt_warn)    */
} tt_extract_stats;

/* Extract the vessel tree of `vol`.  opt NULL = defaults; stats may be NULL.
 * TT_ERR_NOT_FOUND when no vessel is there (seed outside any bright lumen). */
tt_status tt_extract(tt_context *ctx, const tt_volume *vol, const tt_extract_options *opt,
                     tt_tree **out, tt_extract_stats *stats);

/* The same from a binary lumen mask (nonzero = inside) on the grid of `grid`
 * (grid->data is not used; a segmentation from elsewhere, e.g. a mask file).
 * Radii come from the mask's signed distance, refined at its 0.5 level. */
tt_status tt_mask_centerlines(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                              const tt_extract_options *opt, tt_tree **out,
                              tt_extract_stats *stats);

/* ---- Segmentations in (labelmap.c) --------------------------------------- */
/* What a volume holds.  A label image (a segmentation from TotalSegmentator,
 * nnU-Net, a Slicer segment, ...) has integer voxels with a background of 0
 * and at most TT_LABELMAP_MAX_VALUES distinct values; a level set (VMTK) is
 * negative inside and is never guessed. */
typedef enum tt_input_kind {
    TT_INPUT_AUTO = 0,     /* guess: a label image, else an image */
    TT_INPUT_IMAGE = 1,    /* intensities (CT, MR): track the vessels */
    TT_INPUT_LABELMAP = 2, /* a label image: centerlines of a label's mask */
    TT_INPUT_LEVELSET = 3  /* a level set: centerlines of its negative inside */
} tt_input_kind;
#define TT_LABELMAP_MAX_VALUES 256
/* TT_INPUT_LABELMAP or TT_INPUT_IMAGE.  labels (may be NULL) receives up to
 * cap of the non-zero labels, ascending; *count (may be NULL) their number. */
tt_input_kind tt_volume_guess_kind(const tt_volume *vol, double *labels, size_t cap,
                                   size_t *count);
/* "auto", "image", "labelmap", "levelset". */
const char *tt_input_kind_name(tt_input_kind kind);
/* The binary mask (1 inside) of a segmentation: a label image's voxels equal
 * to `label` (label 0: every non-zero voxel), or a level set's negative
 * voxels.  *mask is tt_alloc'ed [voxel count] (caller tt_frees); *inside (may
 * be NULL) the voxels inside.  TT_ERR_NOT_FOUND when nothing is inside (the
 * message lists the labels present). */
tt_status tt_volume_mask(tt_context *ctx, const tt_volume *vol, tt_input_kind kind, int label,
                         uint8_t **mask, size_t *inside);
/* The two radii of a mask (mask_wall.c).  The inscribed radius at LPS p: the
 * radius of the largest ball centred at p inside the mask (its voxels taken
 * as whole boxes), searched to `reach` mm (returned when nothing outside is
 * nearer); 0 when p lies in a voxel outside.  VMTK's
 * MaximumInscribedSphereRadius where p is on the medial axis. */
double tt_mask_inscribed_radius(const tt_volume *grid, const uint8_t *mask, const double p[3],
                                double reach);
/* The wall: every point of `mesh` (a closed surface built from the mask's
 * tree) moves along its normal to the 0.5 level of the mask (trilinear: the
 * voxels' faces), at most `reach` mm (<= 0: 6 voxels); each step is averaged
 * once with its neighbours' (half the voxel staircase), and points
 * whose step would make faces intersect that did not are moved less or not
 * at all (tt_mesh_move_guarded).  Round tubes become the mask's own sections. */
typedef struct tt_mask_wall_stats {
    size_t moved;     /* points moved                                   */
    size_t restored;  /* face pairs whose points went back to the start  */
    size_t held;      /* points moved less than to the wall (the guard)  */
    double median_mm; /* median |step| over all points                   */
    double max_mm;    /* largest |step|                                  */
} tt_mask_wall_stats;
tt_status tt_mesh_to_mask_wall(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                               tt_mesh *mesh, double reach, tt_mask_wall_stats *stats);

/* Topology-preserving 3-D thinning (26-connected object, 6-connected
 * background; Lee, Kashyap, Chu 1994) of mask[dim] in place to a curve
 * skeleton of 0/1 voxels.  *remaining (may be NULL) = skeleton voxels. */
tt_status tt_thin(tt_context *ctx, const size_t dim[3], uint8_t *mask, size_t *remaining);

/* ------------------------------------------------------------------------ */
/* Comparing a tree with a reference (evaluate.c): the Rotterdam coronary    */
/* evaluation framework (Schaap et al. 2009) on trees.  Both trees are       */
/* resampled every step_mm; a point is matched when it lies within the       */
/* reference radius of the other centerline.                                  */
/* ------------------------------------------------------------------------ */
typedef struct tt_compare_options {
    double step_mm;            /* resampling step (default 0.1)                 */
    double ot_min_radius_mm;   /* OT counts reference radius >= this (0.75)     */
    double branch_found;       /* a reference branch is found when this share
                                  of its points is matched (default 0.5)        */
    double branch_min_radius_mm; /* branch counts consider reference branches
                                  of mean radius >= this (default 0)           */
} tt_compare_options;

void tt_compare_options_default(tt_compare_options *opt);

typedef struct tt_compare_result {
    double ov, of, ot;          /* overlaps in [0,1]                           */
    double ai_mm;               /* mean distance of matched points (both ways) */
    double mean_distance_mm;    /* mean distance of matched extracted points    */
    size_t ref_points, tpr, fn; /* reference points: matched / missed           */
    size_t ext_points, tpm, fp; /* extracted points: matched / false            */
    double radius_error_median; /* median |r_ext - r_ref| / r_ref at TPR points */
    double radius_error_mean;   /* signed mean (r_ext - r_ref) / r_ref          */
    size_t ref_branches, ref_branches_found;   /* with mean r >= branch_min_radius */
    size_t ext_branches, ext_branches_spurious;
} tt_compare_result;

tt_status tt_tree_compare(tt_context *ctx, const tt_tree *extracted, const tt_tree *reference,
                          const tt_compare_options *opt, tt_compare_result *result);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_EXTRACTION_H */
