/* Shared by the subcommands: parsing through the stage tables, help, errors,
 * progress on stderr (a bar on a terminal, plain lines otherwise). */
#define _XOPEN_SOURCE 700
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <ftw.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const tt_param_def cli_opt_output_file[] = {
    {"output", TT_PARAM_PATH, NULL, 0, 0, NULL, "the file to write (its extension picks the format)",
     "Output", 'o', TT_PARAM_NO_SLICER, NULL, NULL},
    {"quiet", TT_PARAM_BOOL, "false", 0, 0, NULL, "no progress on stderr", "Quiet", 'q',
     TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

const tt_param_def cli_opt_output_dir[] = {
    {"output", TT_PARAM_PATH, NULL, 0, 0, NULL, "the output directory (must not exist)", "Output",
     'o', TT_PARAM_NO_SLICER, NULL, NULL},
    {"force", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "replace an existing output directory of an earlier run", "Force", 'f', TT_PARAM_NO_SLICER, NULL, NULL},
    {"quiet", TT_PARAM_BOOL, "false", 0, 0, NULL, "no progress on stderr", "Quiet", 'q',
     TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

/* Resource caps of every command (issue 7): a run that would exceed one ends
 * with TT_ERR_LIMIT and a message instead of being killed for memory. */
static const tt_param_def limit_opts[] = {
    {"max-voxels", TT_PARAM_INT, "2000000000", 1, 1e15, NULL,
     "refuse volumes of more voxels (4 bytes each in memory)", "Max voxels", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"max-nodes", TT_PARAM_INT, "50000000", 1, 1e15, NULL,
     "refuse trees of more cross-sections", "Max tree nodes", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"max-faces", TT_PARAM_INT, "0", 0, 1e15, NULL,
     "refuse meshes of more faces, checked before subdividing (0: half this machine's "
     "memory at 512 bytes per face)", "Max faces", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"max-output-mb", TT_PARAM_INT, "16000", 1, 1e12, NULL,
     "refuse to write an output file larger than this many MB", "Max output MB", 0,
     TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static void apply_limits(cli *c)
{
    tt_context_set_limit(c->ctx, TT_LIMIT_VOXELS, (uint64_t)tt_params_int(c->params, "max-voxels"));
    tt_context_set_limit(c->ctx, TT_LIMIT_TREE_NODES, (uint64_t)tt_params_int(c->params, "max-nodes"));
    uint64_t faces = (uint64_t)tt_params_int(c->params, "max-faces");
    tt_context_set_limit(c->ctx, TT_LIMIT_MESH_FACES, faces ? faces : tt_machine_max_faces());
    tt_context_set_limit(c->ctx, TT_LIMIT_OUTPUT_BYTES,
                         (uint64_t)tt_params_int(c->params, "max-output-mb") * 1000000u);
}

double cli_now(void)
{
    return tt_clock_seconds();
}

static const char *type_hint(const tt_param_def *d)
{
    switch (d->type) {
    case TT_PARAM_BOOL: return "";
    case TT_PARAM_INT: return " N";
    case TT_PARAM_DOUBLE: return " X";
    case TT_PARAM_POINT: return " X,Y,Z";
    case TT_PARAM_PATH: return " PATH";
    case TT_PARAM_ENUM: return " CHOICE";
    case TT_PARAM_STRING:
    default: return " TEXT";
    }
}

void cli_print_options(FILE *f, const tt_params *params)
{
    const char *group = NULL;
    for (size_t i = 0; i < tt_params_count(params); i++) {
        const tt_param_def *d = tt_params_def(params, i);
        if (d->flags & TT_PARAM_NO_CLI)
            continue;
        const char *g = tt_params_group(params, i);
        if (!group || strcmp(group, g)) {
            fprintf(f, "\n%s options:\n", g);
            group = g;
        }
        char left[96];
        /* the value this command starts from (its own defaults included) */
        const char *now = tt_params_text(params, d->name);
        int on = d->type == TT_PARAM_BOOL && tt_params_bool(params, d->name);
        if (d->flag)
            snprintf(left, sizeof left, "-%c, --%s%s", d->flag, d->name, type_hint(d));
        else
            snprintf(left, sizeof left, "    --%s%s%s", on ? "[no-]" : "", d->name, type_hint(d));
        fprintf(f, "  %-30s %s", left, d->help ? d->help : "");
        if (d->type == TT_PARAM_ENUM)
            fprintf(f, " [%s]", d->choices);
        if (on)
            fprintf(f, " (default on)");
        else if (now && d->type != TT_PARAM_BOOL)
            fprintf(f, " (default %s)", now);
        if ((d->type == TT_PARAM_INT || d->type == TT_PARAM_DOUBLE) && d->min < d->max)
            fprintf(f, " (range %g..%g)", d->min, d->max);
        fputc('\n', f);
    }
}

static void print_help(FILE *f, const cli_spec *spec, const tt_params *params)
{
    fprintf(f, "usage: tubetree %s %s\n\n%s\n", spec->command, spec->usage, spec->summary);
    cli_print_options(f, params);
    fprintf(f, "\nExit status: 0 on success, else the tt_status code (see `tubetree --help`).\n");
}

int cli_begin(cli *c, const cli_spec *spec, int argc, char **argv)
{
    memset(c, 0, sizeof *c);
    c->command = spec->command;
    c->ctx = tt_context_create(NULL);
    if (!c->ctx) {
        fprintf(stderr, "tubetree %s: out of memory\n", spec->command);
        return TT_ERR_NOMEM;
    }
    tt_status st = tt_params_create(c->ctx, &c->params);
    for (int i = 0; !st && i < 3 && spec->own[i]; i++)
        st = tt_params_add(c->ctx, c->params, spec->command, spec->own[i]);
    if (!st && spec->first)
        st = tt_params_add_stages(c->ctx, c->params, spec->first, spec->last);
    if (!st)
        st = tt_params_add(c->ctx, c->params, "limits", limit_opts);
    for (const char *const *d = spec->defaults; !st && d && d[0]; d += 2)
        st = tt_params_set(c->ctx, c->params, d[0], d[1]);
    if (st) {
        int rc = cli_fail(c, st);
        cli_end(c);
        return rc;
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--"))
            break;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            print_help(stdout, spec, c->params);
            cli_end(c);
            return 0;
        }
    }
    st = tt_params_parse_args(c->ctx, c->params, argc - 1, argv + 1, c->pos, CLI_MAX_POSITIONAL,
                              &c->npos);
    if (!st && c->npos < spec->min_positional)
        st = tt_error(c->ctx, TT_ERR_USAGE, "missing argument: usage: tubetree %s %s",
                      spec->command, spec->usage);
    if (!st && c->npos > spec->max_positional)
        st = tt_error(c->ctx, TT_ERR_USAGE, "unexpected argument '%s'", c->pos[spec->max_positional]);
    if (st) {
        int rc = cli_fail(c, st);
        fprintf(stderr, "(`tubetree %s --help` lists the options)\n", spec->command);
        cli_end(c);
        return rc;
    }
    apply_limits(c);
    c->quiet = tt_params_has(c->params, "quiet") && tt_params_bool(c->params, "quiet");
    c->tty = isatty(STDERR_FILENO);
    return -1;
}

void cli_end(cli *c)
{
    tt_params_destroy(c->params);
    tt_context_destroy(c->ctx);
    c->params = NULL;
    c->ctx = NULL;
}

int cli_fail(cli *c, tt_status st)
{
    if (st == TT_OK)
        return 0;
    const char *m = tt_context_message(c->ctx);
    if (c->bar_open)
        fputc('\n', stderr);
    c->bar_open = 0;
    fprintf(stderr, "tubetree %s: %s\n", c->command, m && *m ? m : tt_status_name(st));
    return (int)st;
}

tt_status cli_run_stages(cli *c, const char *meta, int set_output, const char *first,
                         const char *last, tt_job **job)
{
    *job = NULL;
    const char *out = tt_params_string(c->params, "output");
    if (!out)
        return tt_error(c->ctx, TT_ERR_USAGE, "-o/--output %s is required", meta);
    tt_status st = tt_job_create(c->ctx, job);
    if (!st)
        st = tt_job_set_input(*job, c->pos[0]);
    if (!st && set_output)
        st = tt_job_set_output(*job, out);
    if (!st) {
        tt_job_set_progress(*job, cli_progress, c);
        st = tt_pipeline_run(c->ctx, c->params, first, last, *job);
    }
    return st;
}

/* What the extraction took the study for (the extract stage's facts). */
static void print_intensity(const cli *c, const tt_job *job)
{
    const char *mod = NULL, *why = "";
    double lo = NAN, hi = NAN, vessel = NAN, around = NAN;
    for (size_t i = 0; i < tt_job_fact_count(job); i++) {
        const char *stage, *key, *text;
        double v;
        tt_job_fact_get(job, i, &stage, &key, &v, &text);
        if (!stage || strcmp(stage, "extract"))
            continue;
        if (!strcmp(key, "modality")) mod = text;
        else if (!strcmp(key, "modality_evidence")) why = text ? text : "";
        else if (!strcmp(key, "low_hu")) lo = v;
        else if (!strcmp(key, "high_hu")) hi = v;
        else if (!strcmp(key, "vessel_value")) vessel = v;
        else if (!strcmp(key, "surroundings_value")) around = v;
    }
    if (!mod)
        return;
    int ct = !strcmp(mod, "ct");
    fprintf(stderr, "tubetree %s: %s, from %s; lumen %.4g..%.4g%s, vessel %.4g, surroundings %.4g\n",
            c->command, ct ? "CT (values in HU)"
                        : !strcmp(mod, "unknown") ? "unknown units (band learnt from the data)"
                                                  : "MR (band learnt from the data)",
            why, lo, hi, ct ? " HU" : "", vessel, around);
}

void cli_print_warnings(const cli *c, const tt_job *job)
{
    if (c->quiet || !job)
        return;
    print_intensity(c, job);
    for (size_t i = 0; i < tt_job_warning_count(job); i++)
        fprintf(stderr, "tubetree %s: warning: %s\n", c->command, tt_job_warning(job, i));
}

int cli_progress(void *user, const char *stage, int index, int count, double fraction)
{
    cli *c = user;
    if (c->slicer) {
        double overall = count > 0 ? (index + fraction) / count : fraction;
        printf("<filter-progress>%.4f</filter-progress>\n", overall);
        fflush(stdout);
    }
    if (c->quiet)
        return 0;
    if (fraction <= 0)
        c->stage_start = cli_now();
    if (c->tty) {
        int width = 30, done = (int)(fraction * width + 0.5);
        char bar[64];
        for (int i = 0; i < width; i++)
            bar[i] = i < done ? '#' : '-';
        bar[width] = 0;
        fprintf(stderr, "\r[%d/%d] %-10s %s %3d%%", index + 1, count, stage, bar,
                (int)(fraction * 100 + 0.5));
        c->bar_open = fraction < 1;
        if (fraction >= 1)
            fprintf(stderr, " %.2f s\n", cli_now() - c->stage_start);
    } else if (fraction <= 0) {
        fprintf(stderr, "tubetree: [%d/%d] %s ...\n", index + 1, count, stage);
    } else if (fraction >= 1) {
        fprintf(stderr, "tubetree: [%d/%d] %s done (%.2f s)\n", index + 1, count, stage,
                cli_now() - c->stage_start);
    }
    fflush(stderr);
    return 0;
}

tt_status cli_write_tree(tt_context *ctx, const tt_tree *tree, const char *path,
                         const char *header)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        dot = "";
    if (!strcmp(dot, ".swc") || !strcmp(dot, ".SWC"))
        return tt_swc_write(ctx, tree, path, header);
    if (!strcmp(dot, ".vtp") || !strcmp(dot, ".VTP"))
        return tt_vmtk_write(ctx, tree, path);
    return tt_error(ctx, TT_ERR_USAGE, "%s: unknown centerline format '%s' (use .swc or .vtp)",
                    path, dot);
}

/* Preparation's removals and the pairs it left (main vessels are kept). */
static void summary_prepare(FILE *f, const tt_job *job)
{
    double removed = 0, leaves = 0, left = 0, kept = 0;
    int any = 0;
    for (size_t i = 0; i < tt_job_fact_count(job); i++) {
        const char *stage, *key, *text;
        double v;
        tt_job_fact_get(job, i, &stage, &key, &v, &text);
        if (text || strcmp(stage, "prepare"))
            continue;
        any = 1;
        if (!strcmp(key, "branches_removed")) removed = v;
        else if (!strcmp(key, "short_leaves_removed")) leaves = v;
        else if (!strcmp(key, "self_intersections_left")) left = v;
        else if (!strcmp(key, "branches_kept")) kept = v;
    }
    if (any)
        fprintf(f, "prepare: %.0f branch%s and %.0f short lea%s removed, %.0f face pair%s left "
                "(%.0f main vessel%s kept with pairs)\n", removed, removed == 1 ? "" : "es",
                leaves, leaves == 1 ? "f" : "ves", left, left == 1 ? "" : "s", kept,
                kept == 1 ? "" : "s");
}

void cli_summary(FILE *f, const tt_job *job, const char *outdir, double seconds)
{
    const tt_tile_stats *ts = tt_job_tile_stats(job);
    const tt_mesh *m = tt_job_final_mesh(job);
    const tt_mesh_report *r = tt_job_check(job);
    const tt_tree *t = tt_job_tree(job);
    fprintf(f, "outputs in %s/ (%.1f s):\n", outdir, seconds);
    for (size_t i = 0; i < tt_job_file_count(job); i++) {
        const char *p = tt_job_file(job, i), *slash = strrchr(p, '/');
        fprintf(f, "  %s\n", slash ? slash + 1 : p);
    }
    if (t)
        fprintf(f, "tree:    %zu segments, %zu tree%s, %zu cross-sections\n",
                tt_tree_segment_count(t), tt_tree_component_count(t),
                tt_tree_component_count(t) == 1 ? "" : "s", tt_tree_section_count(t));
    if (ts)
        fprintf(f, "tiling:  %zu branches, %zu joints, %zu leaves -> %zu base quads\n",
                ts->branches, ts->branching_joints, ts->leaves, ts->quads);
    if (m)
        fprintf(f, "surface: %zu vertices, %zu %s\n", m->point_count, m->face_count,
                m->face_size == 4 ? "quads" : "triangles");
    if (r) {
        fprintf(f, "checks:  %s, %s, %zu boundary loop%s",
                r->oriented ? "oriented 2-manifold" : "NOT an oriented 2-manifold",
                r->closed ? "closed" : "open", r->boundary_loops,
                r->boundary_loops == 1 ? "" : "s");
        if (r->self_intersections_checked)
            fprintf(f, ", %zu self-intersection%s", r->self_intersections,
                    r->self_intersections == 1 ? "" : "s");
        fputc('\n', f);
    }
    summary_prepare(f, job);
    if (tt_job_warning_count(job))
        fprintf(f, "warnings: %zu (see report.json)\n", tt_job_warning_count(job));
}

tt_status cli_join(tt_context *ctx, char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size)
        return tt_error(ctx, TT_ERR_USAGE, "%s: path too long", dir);
    return TT_OK;
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

void cli_remove_tree(const char *dir)
{
    nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}
