/*
 * tubetree stages — the stages, their parameters, jobs and the stage runner.
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_STAGES_H
#define TUBETREE_STAGES_H

#include "tubetree/extraction.h"

#ifdef __cplusplus
extern "C" {
#endif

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

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_STAGES_H */
