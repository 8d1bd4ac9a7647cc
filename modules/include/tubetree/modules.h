/*
 * tubetree modules — the third floor: pipeline stages and their registry, and
 * the adapters to OpenSubdiv (subdivision), VTK (mesh and centerline files)
 * and GDCM (DICOM Surface Segmentation).  Same conventions as mesher.h.
 */
#ifndef TUBETREE_MODULES_H
#define TUBETREE_MODULES_H

#include "tubetree/extraction.h"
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

/* The memory guard of subdivision (issue 15): peak bytes per output face of
 * a run (tile, subdivide, fit, check, export), measured on the chest CTA's
 * tree at levels 4 and 5 (peak RSS 77 -> 193 MB for 92672 -> 370688
 * faces: 426 bytes per face), rounded up. */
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


/* ======================================================================== */
/* Mesh export.  Coordinates are LPS mm inside tubetree; the    */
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
/* ======================================================================== */
typedef struct tt_export_options {
    const char *space;  /* "LPS" (default when NULL) or "RAS": RAS negates x and y */
    int triangles;      /* split quads (.vtp .vtk .obj .ply); .stl/.glb always triangles */
    int ascii;          /* .ply / .vtk / .vtp as text (default binary) */
    const char *comment;/* extra header comment or NULL */
    int vtk_version;    /* legacy .vtk: 42 = "DataFile Version 4.2" (default), 51 = 5.1 */
} tt_export_options;

void tt_export_options_default(tt_export_options *opt);
/* Dispatch by the extension of path (case-insensitive).  Written to a
 * temporary name and renamed into place.  opt may be NULL. */
tt_status tt_export_mesh(tt_context *ctx, const tt_mesh *mesh, const char *path,
                         const tt_export_options *opt);
/* Read a mesh file back (.vtp .vtk .stl via VTK's readers, .obj .ply via
 * tt_mesh_read, .glb written by tt_export_mesh, converted back to LPS mm).
 * Coordinates are returned as stored (no space conversion); space (may be
 * NULL, >= 8 bytes) receives the space the file declares, "" if none.
 * STL points are merged by exact position. */
tt_status tt_import_mesh(tt_context *ctx, const char *path, tt_mesh *out, char *space);

/* ======================================================================== */
/* Stages.  The pipeline as a list of replaceable stages:  */
/*                                                                          */
/*   read      path   -> volume   DICOM series / NIfTI / NRRD / MHA          */
/*   extract   volume -> tree     vessel tracking: the raw centerline tree   */
/*   prepare   tree   -> tree     down-sampling, clean joints (--no-prepare) */
/*   tile      tree   -> mesh     the paper's quad base mesh                 */
/*   subdivide mesh   -> mesh     Catmull–Clark, radius-true fit             */
/*   export    mesh   -> path     mesh files, DICOM SEG, preview, checks     */
/*                                                                          */
/* Each stage declares its parameters in a table (tt_param_def).  The CLI's */
/* options and help, the 3D Slicer XML and the C API all read the same      */
/* tables and parse values with the same function (tt_params_set), so a     */
/* range or a choice is checked in one place.                               */
/*                                                                          */
/* A tt_job carries the data between the stages.  A run may start at any   */
/* stage whose input the job can supply: a job holding only an input path  */
/* starts at "read" for volumes and at "prepare" for centerline files       */
/* (SWC, VMTK .vtp, TubeTK .tre: the path is read into the raw tree first), */
/* and it may stop after any stage ("extract" gives just the tree).         */
/* ======================================================================== */

/* The kind of data a stage reads or writes. */
typedef enum tt_kind {
    TT_KIND_NONE = 0,
    TT_KIND_PATH = 1,   /* a file or directory name                 */
    TT_KIND_VOLUME = 2, /* tt_volume                                 */
    TT_KIND_TREE = 3,   /* tt_tree (raw from extract, or prepared)   */
    TT_KIND_MESH = 4    /* tt_mesh (base mesh or surface)            */
} tt_kind;

const char *tt_kind_name(tt_kind kind); /* "path", "volume", ...; never NULL */

typedef enum tt_param_type {
    TT_PARAM_BOOL = 0,   /* "true|false|1|0|yes|no|on|off"; CLI: --name / --no-name  */
    TT_PARAM_INT = 1,    /* decimal integer, range [min, max] when min < max         */
    TT_PARAM_DOUBLE = 2, /* finite number, range [min, max] when min < max          */
    TT_PARAM_STRING = 3, /* any text                                                 */
    TT_PARAM_ENUM = 4,   /* one of choices "a|b|c" (case-insensitive on input)       */
    TT_PARAM_POINT = 5,  /* "x,y,z", LPS mm                                          */
    TT_PARAM_PATH = 6    /* a file or directory name                                 */
} tt_param_type;

/* Flags of a parameter definition. */
enum {
    TT_PARAM_NO_SLICER = 1u << 0, /* not offered in the Slicer CLI module        */
    TT_PARAM_NO_CLI = 1u << 1,    /* not offered on the command line             */
    TT_PARAM_ADVANCED = 1u << 2,  /* Slicer: in a collapsed "advanced" group     */
    TT_PARAM_OUTPUT = 1u << 3,    /* PATH: a file the program writes (Slicer channel output) */
    TT_PARAM_MODEL = 1u << 4,     /* PATH: Slicer passes a model node (geometry type=model)  */
    TT_PARAM_IMAGE = 1u << 5,     /* PATH: Slicer passes an image node (a volume, as NRRD)   */
    TT_PARAM_POSITIONAL = 1u << 6, /* PATH: the command's positional argument (Slicer index) */
    TT_PARAM_REPEAT = 1u << 7     /* POINT: may be given several times on the command line
                                     (or "x,y,z;x,y,z"): a list                              */
};

/* One parameter.  Tables are static arrays terminated by an entry whose name
 * is NULL.  Names are lowercase words joined by '-' ("spacing-factor"); they
 * are the long option (--spacing-factor) and, with '-' -> '_', the Slicer
 * parameter name and longflag (--spacing_factor: the command line accepts
 * both spellings, '-' and '_' are the same in option names).  Names are
 * unique across all stages of the registry.  A boolean whose default is on
 * is offered to Slicer as its "no_" form (a checkbox that turns it off):
 * off_label and off_help say what that checkbox does ("Leave ends open"). */
typedef struct tt_param_def {
    const char *name;
    tt_param_type type;
    const char *default_value; /* as text, parsed like user input; NULL = unset */
    double min, max;           /* INT/DOUBLE range, inclusive, used when min < max */
    const char *choices;       /* ENUM: "direction|diameter|subtree"             */
    const char *help;          /* one sentence for --help and the Slicer tooltip  */
    const char *label;         /* Slicer label ("Spacing factor"); NULL = name    */
    char flag;                 /* short option letter ('o') or 0                  */
    unsigned flags;            /* TT_PARAM_* flags                                */
    const char *off_label;     /* BOOL on by default: label of --no-NAME ("Keep ends open") */
    const char *off_help;      /* BOOL on by default: what --no-NAME does           */
} tt_param_def;

typedef struct tt_job tt_job;
typedef struct tt_params tt_params;

/* A stage.  run() reads the job's input kind and stores its output kind in
 * the job (tt_job_set_*); it reports progress with tt_job_progress() and
 * must return promptly when that returns TT_ERR_CANCELLED. */
typedef struct tt_stage {
    const char *name;    /* "read", "extract", "prepare", "tile", "subdivide", "export" */
    const char *summary; /* one line */
    tt_kind input, output;
    const tt_param_def *params; /* table, terminated by {NULL} */
    tt_status (*run)(tt_context *ctx, const tt_params *params, tt_job *job);
} tt_stage;

/* The registry: the stages in pipeline order, terminated by NULL. */
const tt_stage *const *tt_stages(void);
size_t tt_stage_count(void);
const tt_stage *tt_stage_find(const char *name); /* NULL if unknown */
/* Position of a stage in the pipeline order (0 = read), -1 if not registered. */
int tt_stage_index(const tt_stage *stage);

/* ---- Parameter values ---------------------------------------------------- */
/* A tt_params holds values for the parameters of one or more tables (the    */
/* stages a command runs, plus a command's own table).  Every value starts   */
/* at its table default.  Getters of a name that the set does not hold       */
/* return the registry default (so a stage always reads a sane value).       */

tt_status tt_params_create(tt_context *ctx, tt_params **out); /* empty set */
void tt_params_destroy(tt_params *params);
/* Add the parameters of a table; `group` names it in help, XML and reports
 * (a stage name, or the command).  A name already in the set is TT_ERR_INTERNAL. */
tt_status tt_params_add(tt_context *ctx, tt_params *params, const char *group,
                        const tt_param_def *table);
/* Add the tables of the stages first..last in pipeline order (NULL = from the
 * first / to the last stage).  Unknown names are TT_ERR_USAGE. */
tt_status tt_params_add_stages(tt_context *ctx, tt_params *params, const char *first,
                               const char *last);

/* THE parser.  Sets `name` from `text`, checking type, range and choices.
 * Errors are TT_ERR_USAGE with a message naming the option, e.g.
 * "--level: 9 is out of range [0, 10]", "--straightest: 'x' is not one of
 * direction|diameter|subtree", "unknown option --lvel".  text NULL resets
 * the value to its default. */
tt_status tt_params_set(tt_context *ctx, tt_params *params, const char *name, const char *text);
/* Parse command-line arguments: "--name value", "--name=value", "-f value",
 * bool "--name" / "--no-name", "--" ends options.  Arguments that are not
 * options are stored in order into positional[0..max_positional-1] (pointers
 * into argv) and counted in *n_positional; more than max_positional is
 * TT_ERR_USAGE.  "--help" is not handled here. */
tt_status tt_params_parse_args(tt_context *ctx, tt_params *params, int argc, char **argv,
                               const char **positional, int max_positional, int *n_positional);

int tt_params_has(const tt_params *params, const char *name); /* in this set */
int tt_params_is_set(const tt_params *params, const char *name); /* explicitly set */
int tt_params_bool(const tt_params *params, const char *name);
long tt_params_int(const tt_params *params, const char *name);
double tt_params_double(const tt_params *params, const char *name);
/* STRING, PATH and ENUM (the canonical choice); NULL when unset. */
const char *tt_params_string(const tt_params *params, const char *name);
int tt_params_enum(const tt_params *params, const char *name); /* index in choices, -1 unset */
int tt_params_point(const tt_params *params, const char *name, double xyz[3]); /* 1 when set */
/* A TT_PARAM_REPEAT point list: writes up to max points, returns how many are set. */
size_t tt_params_points(const tt_params *params, const char *name, double (*xyz)[3], size_t max);
/* The value as canonical text ("2", "true", "1.5,0,-3"); NULL when unset. */
const char *tt_params_text(const tt_params *params, const char *name);

/* Iterate over a set (help, XML, report): i in [0, tt_params_count). */
size_t tt_params_count(const tt_params *params);
const tt_param_def *tt_params_def(const tt_params *params, size_t i);
const char *tt_params_group(const tt_params *params, size_t i);
/* The definition of `name` in any registered stage table, NULL if none. */
const tt_param_def *tt_param_find(const char *name, const tt_stage **stage);

/* ---- Jobs ------------------------------------------------------------------ */
/* A job owns the data it holds; tt_job_set_* take ownership of the object
 * (and destroy what the slot held before).  Getters return NULL when empty. */
tt_status tt_job_create(tt_context *ctx, tt_job **out);
void tt_job_destroy(tt_job *job);

tt_status tt_job_set_input(tt_job *job, const char *path); /* copied */
const char *tt_job_input(const tt_job *job);
/* Output: a file (one mesh or tree, by extension) and/or a directory that
 * export fills with the standard set (surface.vtp, surface.stl, ...). */
tt_status tt_job_set_output(tt_job *job, const char *path);
const char *tt_job_output(const tt_job *job);
tt_status tt_job_set_outdir(tt_job *job, const char *dir);
const char *tt_job_outdir(const tt_job *job);

/* The volume lives inside the job (initialised; empty until read fills it). */
tt_volume *tt_job_volume(tt_job *job);
/* 1 when the job holds data of that kind (PATH: an input path; VOLUME: voxels;
 * TREE: a raw or prepared tree; MESH: a base mesh or surface with faces). */
int tt_job_has(const tt_job *job, tt_kind kind);
void tt_job_set_raw_tree(tt_job *job, tt_tree *tree);   /* from extract or a file */
const tt_tree *tt_job_raw_tree(const tt_job *job);
void tt_job_set_tree(tt_job *job, tt_tree *tree);       /* prepared (input of tile) */
/* The prepared tree, or the raw tree when preparation has not run. */
const tt_tree *tt_job_tree(const tt_job *job);
/* The fit target of the prepared tree (tt_prepare_with_target: the cleaned
 * input, every branch of it), the tree subdivide fits the
 * surface to; set by prepare after tt_job_set_tree, which drops it (a new
 * prepared tree has its own target). */
void tt_job_set_fit_tree(tt_job *job, tt_tree *tree);
/* The fit target, or tt_job_tree() when none was set (--no-prepare: the
 * cross-sections as given are the geometry). */
const tt_tree *tt_job_fit_tree(const tt_job *job);
/* Meshes live inside the job: a stage fills the struct the job returns. */
tt_mesh *tt_job_base_mesh(tt_job *job);    /* from tile */
tt_mesh *tt_job_surface(tt_job *job);      /* from subdivide */
/* The final mesh: the surface when subdivide ran, else the base mesh; NULL if none. */
const tt_mesh *tt_job_final_mesh(const tt_job *job);
void tt_job_set_tile_stats(tt_job *job, const tt_tile_stats *stats);
const tt_tile_stats *tt_job_tile_stats(const tt_job *job); /* NULL before tile */
void tt_job_set_check(tt_job *job, const tt_mesh_report *report);
const tt_mesh_report *tt_job_check(const tt_job *job);    /* NULL before export */

/* Facts for the report: per stage, in the order recorded.  Numbers ("branches"
 * = 12) and strings ("series_uid").  The current stage is the group. */
tt_status tt_job_fact(tt_job *job, const char *key, double value);
tt_status tt_job_fact_text(tt_job *job, const char *key, const char *value);
/* Files the run wrote (final paths), for the summary and the report. */
tt_status tt_job_add_file(tt_job *job, const char *path);
size_t tt_job_file_count(const tt_job *job);
const char *tt_job_file(const tt_job *job, size_t i);

/* Per-stage record, filled by tt_pipeline_run. */
typedef struct tt_stage_record {
    const char *stage;     /* stage name */
    tt_status status;
    double seconds;        /* wall time */
    double cpu_seconds;    /* user + system time of the process during the stage */
    double peak_rss_mb;    /* process peak resident memory at the end of the stage */
    double rss_mb;         /* resident memory at the end of the stage */
    size_t first_warning;  /* warnings [first_warning, first_warning + warnings) of */
    size_t warnings;       /* the job came from this stage                        */
} tt_stage_record;
size_t tt_job_record_count(const tt_job *job);
const tt_stage_record *tt_job_record(const tt_job *job, size_t i);
/* Warnings collected from the context after each stage (copied). */
size_t tt_job_warning_count(const tt_job *job);
const char *tt_job_warning(const tt_job *job, size_t i);
/* Facts, for reports: i in [0, tt_job_fact_count). text is NULL for numbers. */
size_t tt_job_fact_count(const tt_job *job);
void tt_job_fact_get(const tt_job *job, size_t i, const char **stage, const char **key,
                     double *value, const char **text);

/* Progress.  The callback sees the stage, its position (index of count) and
 * the fraction done within it (0..1); a nonzero return cancels the run.
 * tt_job_cancel() may be called from another thread. */
typedef int (*tt_progress_fn)(void *user, const char *stage, int index, int count,
                              double fraction);
void tt_job_set_progress(tt_job *job, tt_progress_fn fn, void *user);
void tt_job_cancel(tt_job *job);
/* For stages: report progress; returns TT_ERR_CANCELLED (with a message)
 * when the run was cancelled, TT_OK otherwise. */
tt_status tt_job_progress(tt_context *ctx, tt_job *job, double fraction);

/* Run the stages first..last in order (NULL first: chosen from what the job
 * holds — volume: extract, input path of a centerline file (.swc .vtp .tre):
 * prepare, other input path: read; NULL last: export).  Records timings,
 * memory and warnings per stage.  On failure the context holds the message
 * of the failing stage and the job keeps what earlier stages produced. */
tt_status tt_pipeline_run(tt_context *ctx, const tt_params *params, const char *first,
                          const char *last, tt_job *job);
/* VMTK centerlines.  Read: every line of the .vtp is an
 * inlet -> outlet path; radius from the point array radius_array (NULL =
 * "MaximumInscribedSphereRadius"); paths are split where they part (points
 * within tolerance x radius follow the tree, tolerance <= 0 = 0.5), see
 * tt_tree_from_paths.  Write: one polyline per leaf from its root, radius as
 * MaximumInscribedSphereRadius, through a temporary name.  Units as given. */
tt_status tt_vmtk_read(tt_context *ctx, const char *path, const char *radius_array,
                       double tolerance, tt_tree **out);
tt_status tt_vmtk_write(tt_context *ctx, const tt_tree *tree, const char *path);
/* The same in a space: "LPS" (as the tree is) or "RAS" (x and y negated,
 * 3D Slicer's world); the SPACE field names it.  The file is VMTK's layout
 * after vmtkbranchextractor + vmtkcenterlineattributes: one line cell per
 * tract (a tree segment on a root -> leaf centerline), point arrays
 * MaximumInscribedSphereRadius and Abscissas, cell arrays CenterlineIds,
 * TractIds, Blanking (0) and GroupIds (the segment index: the surface's
 * SegmentId when the surface was tiled from this tree; tt_vmtk_write_groups
 * for another).  tt_vmtk_read joins
 * the tracts again and converts RAS back. */
tt_status tt_vmtk_write_space(tt_context *ctx, const tt_tree *tree, const char *path,
                              const char *space);
/* The same with GroupIds from groups[segment of tree] (NULL: the segment
 * index), e.g. tt_tree_group_ids of the tree the surface was tiled from. */
tt_status tt_vmtk_write_groups(tt_context *ctx, const tt_tree *tree, const int32_t *groups,
                               const char *path, const char *space);
/* Which segment of `tiled` (the prepared tree a surface was tiled from: the
 * surface's SegmentId) each segment of `fit` (the tree written as
 * centerlines, e.g. the fit target) runs along: *groups [segment count of
 * fit], tt_alloc'ed.  Rule: every cross-section of a fit segment but its
 * joint copy votes for the tiled segment whose round cone is nearest to its
 * centre (tt_ideal_distance's segment); the most votes win (ties: the lower
 * index).  Sections whose centre is more than 0.25 radius outside the tiled
 * tubes do not vote; a segment with no vote (a branch preparation removed:
 * no faces on the surface) gets -1. */
tt_status tt_tree_group_ids(tt_context *ctx, const tt_tree *fit, const tt_tree *tiled,
                            int32_t **groups);

/* 3D Slicer markups (.mrk.json, schema v1.0.3).  Write: one "Curve" per tree
 * segment (its cross-sections as control points, in `space` "LPS" or "RAS"),
 * its radii as the measurement "Radius" (mm; value = mean, one value per
 * control point).  Read: every control point of every markup of the file,
 * converted to LPS from the coordinateSystem the file declares (LPS when it
 * declares none); *xyz [3 * *n] tt_alloc'ed. */
tt_status tt_markups_write_curves(tt_context *ctx, const tt_tree *tree, const char *path,
                                  const char *space);
tt_status tt_markups_read_points(tt_context *ctx, const char *path, double **xyz, size_t *n);

/* One 1-component point or cell array of a .vtp file ("GroupIds"), as
 * doubles (*values [*n] tt_alloc'ed), and its SPACE field (space[8], "" when
 * it has none; space may be NULL).  name NULL: the points as stored
 * (*values [3 * *n], no space conversion). */
tt_status tt_vtp_read_array(tt_context *ctx, const char *path, const char *name,
                            double **values, size_t *n, char space[8]);

/* 1 when path names a centerline file by its extension (.swc .vtp .tre). */
int tt_is_tree_path(const char *path);
/* Read a centerline file into a tree by extension (SWC, VMTK .vtp, TubeTK
 * .tre), scaled by the "units" parameter to mm. */
tt_status tt_tree_read_any(tt_context *ctx, const tt_params *params, const char *path,
                           tt_tree **out);

/* ======================================================================== */
/* DICOM Surface Segmentation.  GDCM writes it (gdcm_seg.cxx); */
/* everything else — UIDs, triangles, the source's identity — is C.         */
/* ======================================================================== */
typedef struct tt_seg_options {
    const char *label;             /* Segment Label (default "Vessels")                   */
    const char *description;       /* Segment Description, or NULL                        */
    const char *series_description;/* default "tubetree vessel surface"                   */
    const char *algorithm_name;    /* default "tubetree"                                  */
    const char *algorithm_version; /* default TT_VERSION_STRING                           */
    /* Segmented Property Type (code value, scheme, meaning), e.g. SCT 59820001
     * "Blood vessel" (default) or SCT 51114001 "Artery".  The category is always
     * SCT 91723000 "Anatomical Structure". */
    const char *type_code, *type_scheme, *type_meaning;
    unsigned char color[3];        /* sRGB, stored as CIELab (default 216, 101, 79)      */
    double opacity;                /* Recommended Presentation Opacity (default 1)        */
    int series_number;             /* default 9001                                       */
    /* 0: fresh UIDs (2.25.<random seed>, tt_dicom_uid) for the new series and instance.
     * 1: UIDs derived from the source series UID, the label and the surface's
     *    points and faces, so the same input gives the same UIDs (and, with
     *    SOURCE_DATE_EPOCH set, the same bytes). */
    int reproducible_uids;
} tt_seg_options;

void tt_seg_options_default(tt_seg_options *opt);

/* Write `surface` (quads or triangles, LPS mm, outward orientation) as a DICOM
 * Surface Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.5, explicit VR
 * little endian) to path (temporary name, renamed at the end).  With a source
 * the file joins the CT's Patient, Study and Frame of Reference and references
 * its series and every instance (Referenced Series Sequence and Segment Surface
 * Source Instance Sequence); source == NULL makes a new Study and Frame of
 * Reference and records a warning.  Points are stored as 32-bit floats;
 * quads are split into two triangles each (tt_mesh_triangulate); indices are
 * 32-bit, 1-based (Long Triangle Point Index List).  opt may be NULL. */
tt_status tt_write_surface_segmentation(tt_context *ctx, const tt_mesh *surface,
                                        const tt_volume_meta *source,
                                        const tt_seg_options *opt, const char *path);

/* What tt_read_surface_segmentation finds besides the mesh (UIDs <= 64 chars). */
typedef struct tt_seg_info {
    char sop_class_uid[65], sop_instance_uid[65], series_uid[65], study_uid[65];
    char frame_of_reference_uid[65];
    char referenced_series_uid[65];   /* first item of the Referenced Series Sequence */
    size_t referenced_instances;      /* instances listed for that series              */
    char label[65];                   /* Segment Label of the first segment            */
    char transfer_syntax[65];
} tt_seg_info;

/* Read the first surface of a Surface Segmentation file into `out` (initialised,
 * replaced): triangles, points as stored (float -> double), indices made
 * 0-based.  info may be NULL.  Errors name the file and what is missing. */
tt_status tt_read_surface_segmentation(tt_context *ctx, const char *path, tt_mesh *out,
                                       tt_seg_info *info);

/* ======================================================================== */
/* Label maps (owner: install): the surface voxelised on the CT's grid, for */
/* viewers that show label maps (3D Slicer, OHIF) rather than surfaces:     */
/* a NIfTI/NRRD label map (tt_labelmap_write) and a DICOM Segmentation.     */
/* ======================================================================== */

/* The closed surface voxelised on the grid of `grid` (its geometry;
 * grid->data is not read): *mask[dim[0]*dim[1]*dim[2]] (tt_alloc'ed, voxel
 * order as tt_volume data) is 1 where the voxel centre lies inside, else 0.
 * Inside = an odd number of crossings of the surface below the voxel on a
 * line along the grid's third index axis (ray parity; the lines are offset
 * by 1e-4 voxel so they miss vertices and edges).  Quads or triangles, LPS
 * mm.  *inside (may be NULL) = voxels set.  Cost: faces x the columns
 * their footprint covers, plus sorting the crossings of each column. */
tt_status tt_surface_labelmap(tt_context *ctx, const tt_mesh *surface, const tt_volume *grid,
                              uint8_t **mask, size_t *inside);

/* Write mask (as tt_surface_labelmap's, 0 / nonzero) as a DICOM
 * Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.4, Segmentation Type
 * BINARY, explicit VR little endian): one 1-bit frame per slice of the grid
 * (frame k = slice k, rows along index j, columns along index i), one
 * segment with opt's label, codes and colour (tt_seg_options as for the
 * Surface Segmentation; opt NULL = defaults, series "tubetree vessel
 * labelmap").  With a source it joins the CT's Patient, Study and Frame of
 * Reference and references its series and instances (Common Instance
 * Reference); when the grid's slices are the source's instances (not
 * resampled) each frame names its slice (Derivation Image).  source NULL:
 * a new Study and Frame of Reference, with a warning.  Temporary name,
 * renamed at the end. */
tt_status tt_write_labelmap_segmentation(tt_context *ctx, const tt_volume *grid,
                                         const uint8_t *mask, const tt_volume_meta *source,
                                         const tt_seg_options *opt, const char *path);

/* Read a BINARY Segmentation whose frames lie on slices of `grid` (same
 * rows, columns and orientation; each frame's position on a slice) into
 * *mask (tt_alloc'ed, voxel order; the union of its segments; slices
 * without a frame are 0).  info may be NULL.  Errors name the file and what
 * does not match. */
tt_status tt_read_labelmap_segmentation(tt_context *ctx, const char *path, const tt_volume *grid,
                                        uint8_t **mask, tt_seg_info *info);

/* ======================================================================== */
/* Preview picture: the surface over maximum-intensity projections of the  */
/* volume, made without a display (preview.c, preview_project.c,           */
/* preview_raster.c; PNG through libspng).  Panels, left to right: the      */
/* frontal projection (seen from the front: the patient's right on the left */
/* of the picture, head at the top), the same with the surface, and a       */
/* lateral view from the patient's left with the surface (anterior on the   */
/* left).                                                                    */
/* ======================================================================== */
typedef struct tt_preview_options {
    unsigned max_size;            /* longest side of a panel in pixels (default 1024, >= 16) */
    double window_center;         /* display window in the volume's units; default NAN:    */
    double window_width;          /* from the vessel the surface models (the volume sampled
                                     just inside the surface: its median shown at 80 % of
                                     white, against soft tissue on CT or the projection's
                                     median otherwise); without a surface, or width <= 0,
                                     the projection's 0.5 / 99.5 percentiles               */
    unsigned char color[3];       /* surface colour (default 235, 90, 60)                */
    double opacity;               /* surface over the projection, 0..1 (default 0.55)    */
    int outline;                  /* draw the silhouette opaque (default 1)              */
    double margin_mm;             /* around the surface when there is no volume (10)     */
    int annotate;                 /* the patient's sides at the top corners, a scale bar (1) */
    int side_by_side;             /* with a volume and a surface: the projection alone on
                                     the left, with the surface on the right, so vessels
                                     the surface misses or invents stand out (1)         */
    int lateral;                  /* side by side: a lateral panel as well (1)           */
    int suppress_bone;            /* CT with a surface: voxels far brighter than the
                                     vessel (cortical bone, metal) are not projected (1) */
} tt_preview_options;

void tt_preview_options_default(tt_preview_options *opt);

/* Where the panels lie in patient space: frontal panel pixel (col,row) has
 * its centre at L = x0 + (col + 0.5) * mm_per_pixel,
 * S = z0 - (row + 0.5) * mm_per_pixel (LPS x and z; the projection runs along
 * y, anterior to posterior); lateral panel pixel (col,row) at
 * P = y0 + (col + 0.5) * mm_per_pixel and the same S (projected along x).
 * The picture is picture_width x height; the frontal panel with the surface
 * starts at picture column overlay_x (0 when there is one panel), the
 * lateral one at lateral_x (0 when there is none); max_size applies to each
 * panel. */
typedef struct tt_preview_layout {
    unsigned width, height;       /* of the frontal panels */
    double mm_per_pixel;
    double x0, z0;                /* left edge (min x) and top edge (max z), mm */
    unsigned picture_width;       /* the whole picture */
    unsigned overlay_x;           /* first column of the frontal panel with the surface */
    unsigned lateral_x;           /* first column of the lateral panel, 0 = none */
    unsigned lateral_width;       /* its width (0 = none) */
    double y0;                    /* its left edge (min y, anterior), mm */
} tt_preview_layout;

/* The layout tt_render_preview uses: the volume's physical extent when vol is
 * given (projected along y), else the surface's bounding box plus margin. */
tt_status tt_preview_layout_for(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, tt_preview_layout *layout);

/* Render and write an RGB PNG (temporary name, renamed).  vol may be NULL
 * (surface only, on black); surface may be NULL or empty (projection only);
 * not both.  opt may be NULL.  The projection follows the volume's direction
 * cosines: an oblique or tilted volume is projected along the patient's
 * anterior–posterior axis, not along an index axis. */
tt_status tt_render_preview(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                            const tt_preview_options *opt, const char *path);

/* The same into memory: rgb[3 * picture_width * height] (tt_alloc'ed; caller
 * tt_frees). */
tt_status tt_render_preview_rgb(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, unsigned char **rgb,
                                tt_preview_layout *layout);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_MODULES_H */
