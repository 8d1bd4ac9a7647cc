/* What the tubetree subcommands share: option parsing through the stage
 * parameter tables, --help from the same tables, messages, progress. */
#ifndef TT_APPS_CLI_H
#define TT_APPS_CLI_H

#include "tubetree/tubetree.h"

#include <stdio.h>

#define CLI_MAX_POSITIONAL 8

typedef struct cli {
    const char *command;  /* "mesh" */
    tt_context *ctx;
    tt_params *params;
    const char *pos[CLI_MAX_POSITIONAL];
    int npos;
    int quiet;
    /* progress state */
    int tty;
    int bar_open;         /* a progress bar line without its newline */
    double stage_start;
    int slicer;           /* print Slicer's <filter-progress> on stdout */
} cli;

typedef struct cli_spec {
    const char *command;   /* "mesh" */
    const char *usage;     /* "TREE -o OUT [options]" */
    const char *summary;   /* what it does, one paragraph */
    const char *first, *last; /* stages whose options it takes (NULL: none) */
    const tt_param_def *own[3]; /* the command's own option tables, NULL-terminated */
    int min_positional, max_positional;
    /* defaults that differ from the stage tables for this command: pairs
     * name, value, terminated by NULL */
    const char *const *defaults;
} cli_spec;

/* Parse argv (argv[0] = the command name).  Returns -1 when the command
 * should go on, else the exit code (0 after --help; the status after a
 * usage error, already printed).  On -1 the caller must cli_end(). */
int cli_begin(cli *c, const cli_spec *spec, int argc, char **argv);
void cli_end(cli *c);
/* Print "tubetree CMD: MESSAGE" for a failed status and return it. */
int cli_fail(cli *c, tt_status st);
/* The job of a command that runs stages first..last on its positional input:
 * -o/--output must be given ("-o/--output META is required" otherwise), the
 * job is created with the input (and, when set_output, the output path) and
 * run with the command's progress.  *job is NULL or the caller's to destroy. */
tt_status cli_run_stages(cli *c, const char *meta, int set_output, const char *first,
                         const char *last, tt_job **job);
/* Print the job's warnings as "tubetree CMD: warning: ..." unless quiet. */
void cli_print_warnings(const cli *c, const tt_job *job);
/* Progress callback for tt_job_set_progress (user = cli*). */
int cli_progress(void *user, const char *stage, int index, int count, double fraction);
/* Seconds on a monotonic clock. */
double cli_now(void);
/* The options of a parameter set, grouped, for --help. */
void cli_print_options(FILE *f, const tt_params *params);
/* Write a tree by the extension of path (.swc with header comment lines, or VMTK .vtp). */
tt_status cli_write_tree(tt_context *ctx, const tt_tree *tree, const char *path,
                         const char *header);
/* Where the outputs are and a short summary (branches, quads, checks, time). */
void cli_summary(FILE *f, const tt_job *job, const char *outdir, double seconds);
/* dir/name into buf (TT_ERR_USAGE when too long). */
tt_status cli_join(tt_context *ctx, char *buf, size_t size, const char *dir, const char *name);
/* Remove a directory tree this program created. */
void cli_remove_tree(const char *dir);
/* The phantom study into dir: dir/dicom/ (series path into `series`) and
 * dir/truth.swc. */
tt_status cli_write_phantom(cli *c, const tt_phantom_options *o, const char *dir, char *series,
                            size_t size);
/* Common own options. */
extern const tt_param_def cli_opt_output_file[]; /* -o/--output (path), --quiet */
extern const tt_param_def cli_opt_output_dir[];  /* -o/--output (dir), --force, --quiet */

#endif
