/* The stage framework: registry, the one parameter parser, jobs, the
 * pipeline runner (progress, cancellation), tt_run's atomic output
 * directory, the Slicer XML. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/pipeline.h"

#include <ctype.h>
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- registry ---------------------------------------------------------- */

TEST(stages_registry_tables_valid)
{
    static const char *const order[] = {"read", "extract", "prepare", "tile", "subdivide", "export"};
    CHECK_EQ(tt_stage_count(), 6);
    for (size_t i = 0; i < 6; i++) {
        const tt_stage *s = tt_stages()[i];
        CHECK(s && s->run && s->summary);
        CHECK_MSG(!strcmp(s->name, order[i]), "stage %zu is %s", i, s->name);
        CHECK(tt_stage_find(order[i]) == s);
        CHECK_EQ(tt_stage_index(s), (long long)i);
        if (i > 0) /* each stage reads what the one before writes */
            CHECK_MSG(tt_stages()[i - 1]->output == s->input, "%s -> %s", tt_stages()[i - 1]->name,
                      s->name);
        for (const tt_param_def *d = s->params; d->name; d++) {
            for (const char *c = d->name; *c; c++)
                CHECK_MSG(islower((unsigned char)*c) || isdigit((unsigned char)*c) || *c == '-',
                          "name %s", d->name);
            CHECK_MSG(d->help && *d->help, "%s has no help", d->name);
            const tt_stage *owner = NULL;
            CHECK(tt_param_find(d->name, &owner) == d && owner == s); /* unique names */
            if (d->type == TT_PARAM_ENUM)
                CHECK_MSG(d->choices && d->default_value, "%s", d->name);
        }
    }
    CHECK(tt_stage_find("nope") == NULL);
    CHECK(tt_stages()[6] == NULL);
    /* every default parses and lies in its range (tt_params_add parses them) */
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, NULL, NULL));
    size_t n = 0;
    for (size_t i = 0; i < 6; i++)
        for (const tt_param_def *d = tt_stages()[i]->params; d->name; d++)
            n++;
    CHECK_EQ(tt_params_count(p), n);
    /* a table added twice is a bug, reported */
    CHECK_EQ(tt_params_add(ctx, p, "tile", tt_stage_find("tile")->params), TT_ERR_INTERNAL);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- the parser ---------------------------------------------------------- */

static int message_has(tt_context *ctx, const char *what)
{
    const char *m = tt_context_message(ctx);
    if (!strstr(m, what)) {
        fprintf(stderr, "message '%s' lacks '%s'\n", m, what);
        return 0;
    }
    return 1;
}

TEST(params_set_checks_type_range_choice)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "prepare", "export"));
    /* defaults */
    CHECK_EQ(tt_params_int(p, "level"), 2);
    CHECK(!tt_params_is_set(p, "level"));
    CHECK_EQ(tt_params_enum(p, "straightest"), 0);
    CHECK_EQ(tt_params_bool(p, "prepare"), 1);
    CHECK(!strcmp(tt_params_string(p, "space"), "LPS"));
    /* good values */
    CHECK_OK(ctx, tt_params_set(ctx, p, "level", " 3 "));
    CHECK_EQ(tt_params_int(p, "level"), 3);
    CHECK(tt_params_is_set(p, "level"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "straightest", "Subtree"));
    CHECK_EQ(tt_params_enum(p, "straightest"), 2);
    CHECK(!strcmp(tt_params_string(p, "straightest"), "subtree")); /* canonical */
    CHECK_OK(ctx, tt_params_set(ctx, p, "caps", "yes"));
    CHECK_EQ(tt_params_bool(p, "caps"), 1);
    CHECK_OK(ctx, tt_params_set(ctx, p, "spacing-factor", "0.5"));
    CHECK_NEAR(tt_params_double(p, "spacing-factor"), 0.5, 0);
    CHECK_OK(ctx, tt_params_set(ctx, p, "space", "ras"));
    CHECK(!strcmp(tt_params_string(p, "space"), "RAS"));
    /* bad values: TT_ERR_USAGE naming the option, value kept */
    CHECK_EQ(tt_params_set(ctx, p, "level", "11"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--level") && message_has(ctx, "range"));
    CHECK_EQ(tt_params_set(ctx, p, "level", "-1"), TT_ERR_USAGE);
    CHECK_EQ(tt_params_set(ctx, p, "level", "2.5"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--level") && message_has(ctx, "integer"));
    CHECK_EQ(tt_params_set(ctx, p, "level", ""), TT_ERR_USAGE);
    CHECK_EQ(tt_params_set(ctx, p, "level", "99999999999999999999999"), TT_ERR_USAGE);
    CHECK_EQ(tt_params_int(p, "level"), 3);
    CHECK_EQ(tt_params_set(ctx, p, "straightest", "longest"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--straightest") && message_has(ctx, "direction|diameter|subtree"));
    CHECK_EQ(tt_params_set(ctx, p, "straightest", "dir"), TT_ERR_USAGE); /* no prefixes */
    CHECK_EQ(tt_params_set(ctx, p, "caps", "maybe"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--caps"));
    CHECK_EQ(tt_params_set(ctx, p, "spacing-factor", "nan"), TT_ERR_USAGE);
    CHECK_EQ(tt_params_set(ctx, p, "spacing-factor", "inf"), TT_ERR_USAGE);
    CHECK_EQ(tt_params_set(ctx, p, "spacing-factor", "0"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--spacing-factor"));
    CHECK_EQ(tt_params_set(ctx, p, "spacing-factor", "1x"), TT_ERR_USAGE);
    CHECK_NEAR(tt_params_double(p, "spacing-factor"), 0.5, 0);
    CHECK_EQ(tt_params_set(ctx, p, "lvel", "2"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "unknown option --lvel"));
    /* reset to the default */
    CHECK_OK(ctx, tt_params_set(ctx, p, "level", NULL));
    CHECK_EQ(tt_params_int(p, "level"), 2);
    CHECK(!tt_params_is_set(p, "level"));
    tt_params_destroy(p);

    /* points; a stage option not in the set reads as the registry default */
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "extract", "extract"));
    double xyz[3];
    CHECK(!tt_params_point(p, "seed", xyz));
    CHECK(tt_params_string(p, "seed") == NULL);
    CHECK_OK(ctx, tt_params_set(ctx, p, "seed", "1.5, -2,3e1"));
    CHECK(tt_params_point(p, "seed", xyz));
    CHECK_NEAR(xyz[0], 1.5, 0);
    CHECK_NEAR(xyz[1], -2, 0);
    CHECK_NEAR(xyz[2], 30, 0);
    CHECK(!strcmp(tt_params_text(p, "seed"), "1.5,-2,30")); /* canonical, shortest */
    CHECK_OK(ctx, tt_params_set(ctx, p, "radius-min", "0.8"));
    CHECK(!strcmp(tt_params_text(p, "radius-min"), "0.8"));
    CHECK_EQ(tt_params_set(ctx, p, "seed", "1,2"), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--seed"));
    CHECK_EQ(tt_params_set(ctx, p, "seed", "1,2,3,4"), TT_ERR_USAGE);
    CHECK_EQ(tt_params_set(ctx, p, "seed", "1,,3"), TT_ERR_USAGE);
    CHECK(!tt_params_has(p, "level"));
    CHECK_EQ(tt_params_int(p, "level"), 2);
    CHECK_EQ(tt_params_set(ctx, p, "level", "1"), TT_ERR_USAGE); /* not in this set */
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

TEST(params_parse_args_forms)
{
    static const tt_param_def own[] = {
        {"output", TT_PARAM_PATH, NULL, 0, 0, NULL, "out", NULL, 'o', 0, NULL, NULL},
        {"quiet", TT_PARAM_BOOL, "false", 0, 0, NULL, "quiet", NULL, 'q', 0, NULL, NULL},
        {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
    };
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add(ctx, p, "test", own));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "prepare", "subdivide"));
    char *argv[] = {"in.swc", "--level", "1", "--no-prepare", "--caps", "--straightest=diameter",
                    "-o", "out.ply", "-q", "--", "--odd-name"};
    const char *pos[4];
    int npos = -1;
    CHECK_OK(ctx, tt_params_parse_args(ctx, p, 11, argv, pos, 4, &npos));
    CHECK_EQ(npos, 2);
    CHECK(!strcmp(pos[0], "in.swc") && !strcmp(pos[1], "--odd-name"));
    CHECK_EQ(tt_params_int(p, "level"), 1);
    CHECK_EQ(tt_params_bool(p, "prepare"), 0);
    CHECK_EQ(tt_params_bool(p, "caps"), 1);
    CHECK_EQ(tt_params_enum(p, "straightest"), 1);
    CHECK(!strcmp(tt_params_string(p, "output"), "out.ply"));
    CHECK_EQ(tt_params_bool(p, "quiet"), 1);

    /* a repeatable point (--seed): a list, in order */
    tt_params *q;
    CHECK_OK(ctx, tt_params_create(ctx, &q));
    CHECK_OK(ctx, tt_params_add_stages(ctx, q, "extract", "extract"));
    char *seeds[] = {"--seed", "1,2,3", "--seed=4,5,6.5"};
    CHECK_OK(ctx, tt_params_parse_args(ctx, q, 3, seeds, pos, 4, &npos));
    double pts[4][3];
    CHECK_EQ(tt_params_points(q, "seed", pts, 4), (size_t)2);
    CHECK(pts[0][0] == 1 && pts[0][2] == 3 && pts[1][0] == 4 && pts[1][2] == 6.5);
    double one[3];
    CHECK(tt_params_point(q, "seed", one) && one[1] == 2);
    char *badseed[] = {"--seed", "1,2,3", "--seed", "4,5"};
    CHECK_EQ(tt_params_parse_args(ctx, q, 4, badseed, pos, 4, &npos), TT_ERR_USAGE);
    tt_params_destroy(q);

    char *bad1[] = {"--level"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 1, bad1, pos, 4, &npos), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--level") && message_has(ctx, "value"));
    char *bad2[] = {"--bogus", "1"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 2, bad2, pos, 4, &npos), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--bogus"));
    char *bad3[] = {"-x"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 1, bad3, pos, 4, &npos), TT_ERR_USAGE);
    CHECK(message_has(ctx, "-x"));
    char *bad4[] = {"a", "b"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 2, bad4, pos, 1, &npos), TT_ERR_USAGE);
    CHECK(message_has(ctx, "'b'"));
    char *bad5[] = {"--no-level"}; /* --no- only for booleans */
    CHECK_EQ(tt_params_parse_args(ctx, p, 1, bad5, pos, 4, &npos), TT_ERR_USAGE);
    char *bad6[] = {"--level=12"};
    CHECK_EQ(tt_params_parse_args(ctx, p, 1, bad6, pos, 4, &npos), TT_ERR_USAGE);
    CHECK(message_has(ctx, "--level"));
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- the runner ---------------------------------------------------------- */

typedef struct progress_log {
    int calls, cancel_at;
    char last_stage[32];
    double last_fraction;
} progress_log;

static int on_progress(void *user, const char *stage, int index, int count, double fraction)
{
    progress_log *l = user;
    l->calls++;
    snprintf(l->last_stage, sizeof l->last_stage, "%s", stage);
    l->last_fraction = fraction;
    (void)index, (void)count;
    return l->cancel_at && l->calls >= l->cancel_at;
}

TEST(pipeline_tree_to_surface_records_stages)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, "tile", "subdivide"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "level", "1"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "fit", "none"));
    tt_job *job;
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    tt_tree *tree;
    CHECK_OK(ctx, tt_tree_example(ctx, &tree));
    tt_job_set_raw_tree(job, tree);
    CHECK(tt_job_tree(job) == tree);
    CHECK(tt_job_has(job, TT_KIND_TREE) && !tt_job_has(job, TT_KIND_MESH));
    progress_log log = {0, 0, "", 0};
    tt_job_set_progress(job, on_progress, &log);
    CHECK_OK(ctx, tt_pipeline_run(ctx, p, "tile", "subdivide", job));
    const tt_tile_stats *ts = tt_job_tile_stats(job);
    CHECK(ts && ts->quads > 0);
    CHECK_EQ(tt_job_base_mesh(job)->face_count, ts->quads);
    CHECK_EQ(tt_job_surface(job)->face_count, 4 * ts->quads);
    CHECK(tt_job_final_mesh(job) == tt_job_surface(job));
    CHECK_EQ(tt_job_record_count(job), 2);
    CHECK(!strcmp(tt_job_record(job, 0)->stage, "tile"));
    CHECK(!strcmp(tt_job_record(job, 1)->stage, "subdivide"));
    CHECK(tt_job_record(job, 1)->peak_rss_mb > 0);
    CHECK(log.calls >= 4 && !strcmp(log.last_stage, "subdivide") && log.last_fraction == 1.0);
    /* facts are grouped by stage */
    int found = 0;
    for (size_t i = 0; i < tt_job_fact_count(job); i++) {
        const char *stage, *key;
        double v;
        tt_job_fact_get(job, i, &stage, &key, &v, NULL);
        if (!strcmp(stage, "tile") && !strcmp(key, "quads"))
            found = v == (double)ts->quads;
    }
    CHECK(found);
    /* order is checked */
    CHECK_EQ(tt_pipeline_run(ctx, p, "subdivide", "tile", job), TT_ERR_USAGE);
    CHECK_EQ(tt_pipeline_run(ctx, p, "nope", NULL, job), TT_ERR_USAGE);
    CHECK(message_has(ctx, "nope"));
    tt_job_destroy(job);

    /* a stage without its input says which */
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_EQ(tt_pipeline_run(ctx, p, "tile", "tile", job), TT_ERR_USAGE);
    CHECK(message_has(ctx, "tile") && message_has(ctx, "tree"));
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

TEST(pipeline_cancel_stops_the_run)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    tt_job *job;
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    tt_tree *tree;
    CHECK_OK(ctx, tt_tree_example(ctx, &tree));
    tt_job_set_raw_tree(job, tree);
    progress_log log = {0, 3, "", 0}; /* cancel at the start of the second stage */
    tt_job_set_progress(job, on_progress, &log);
    CHECK_EQ(tt_pipeline_run(ctx, p, "tile", "subdivide", job), TT_ERR_CANCELLED);
    CHECK(message_has(ctx, "cancelled"));
    CHECK_EQ(tt_job_record_count(job), 2);
    CHECK_EQ(tt_job_record(job, 1)->status, TT_ERR_CANCELLED);
    CHECK_EQ(tt_job_surface(job)->face_count, 0);
    /* tt_job_cancel from outside (another thread in real use) */
    tt_job_set_progress(job, NULL, NULL);
    tt_job_cancel(job);
    CHECK_EQ(tt_pipeline_run(ctx, p, "tile", "tile", job), TT_ERR_CANCELLED);
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- tt_run's output directory --------------------------------------------- */

static size_t count_entries_with(const char *dir, const char *part)
{
    DIR *d = opendir(dir);
    size_t n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (strstr(e->d_name, part))
            n++;
    if (d)
        closedir(d);
    return n;
}

TEST(run_failure_leaves_no_outdir_and_refuses_existing)
{
    const char *tmp = tt_test_tmpdir();
    char bad[4096], out[4096], existing[4096], keep[4096];
    snprintf(bad, sizeof bad, "%s/bad.swc", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(existing, sizeof existing, "%s/existing", tmp);
    snprintf(keep, sizeof keep, "%s/existing/mine.txt", tmp);
    CHECK(tt_test_write_text(bad, "1 1 0 0 0 1 -1\n2 1 0 0 x 1 1\n"));
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    tt_job *job;
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_EQ(tt_run(ctx, p, bad, out, 0, job), TT_ERR_PARSE);
    CHECK(message_has(ctx, "bad.swc"));
    CHECK(!tt_test_file_exists(out));
    CHECK_EQ(count_entries_with(tmp, ".tmp-"), 0);
    tt_job_destroy(job);

    /* an existing directory is not touched without force, nor with force
     * when it is not an earlier tubetree output */
    CHECK(mkdir(existing, 0777) == 0 && tt_test_write_text(keep, "mine"));
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_EQ(tt_run(ctx, p, bad, existing, 0, job), TT_ERR_EXISTS);
    CHECK(message_has(ctx, "existing") && message_has(ctx, "--force"));
    CHECK_EQ(tt_run(ctx, p, bad, existing, 1, job), TT_ERR_EXISTS);
    CHECK(tt_test_file_exists(keep));
    /* a missing input is named */
    CHECK_EQ(tt_run(ctx, p, "/nonexistent/in.swc", out, 0, job), TT_ERR_IO);
    CHECK(message_has(ctx, "/nonexistent/in.swc"));
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}

/* tt_replace_dir: the new directory in, the old one gone; when the rename
 * fails, the old one back in place and dir named. */
TEST(run_replace_dir_swaps_and_restores)
{
    const char *tmp = tt_test_tmpdir();
    char dir[4096], fresh[4096], path[4200], missing[4096];
    snprintf(dir, sizeof dir, "%s/rd", tmp);
    CHECK(mkdir(dir, 0777) == 0);
    snprintf(path, sizeof path, "%s/old.txt", dir);
    CHECK(tt_test_write_text(path, "old"));
    snprintf(fresh, sizeof fresh, "%s/rd.tmp-%ld-XXXXXX", tmp, (long)getpid());
    CHECK(mkdtemp(fresh) != NULL);
    snprintf(path, sizeof path, "%s/new.txt", fresh);
    CHECK(tt_test_write_text(path, "new"));
    tt_context *ctx = tt_context_create(NULL);
    CHECK_OK(ctx, tt_replace_dir(ctx, fresh, dir));
    CHECK(!tt_test_file_exists(fresh));
    snprintf(path, sizeof path, "%s/new.txt", dir);
    CHECK(tt_test_file_exists(path));
    snprintf(path, sizeof path, "%s/old.txt", dir);
    CHECK(!tt_test_file_exists(path));
    CHECK_EQ(count_entries_with(tmp, "rd.old-"), 0);
    mode_t um = umask(0);
    umask(um);
    struct stat sb;
    CHECK(stat(dir, &sb) == 0);
    CHECK_EQ(sb.st_mode & 0777, 0777 & ~um); /* not mkdtemp's 0700 */
    /* the rename fails (no such tmp): the old directory is back */
    snprintf(missing, sizeof missing, "%s/rd.tmp-missing", tmp);
    CHECK_EQ(tt_replace_dir(ctx, missing, dir), TT_ERR_IO);
    CHECK(message_has(ctx, dir) && message_has(ctx, "into place"));
    snprintf(path, sizeof path, "%s/new.txt", dir);
    CHECK(tt_test_file_exists(path));
    CHECK_EQ(count_entries_with(tmp, "rd.old-"), 0);
    tt_context_destroy(ctx);
    return 0;
}

/* ---- Slicer XML ------------------------------------------------------------- */

/* Minimal well-formedness check: tags balance, attributes quoted, only the
 * five predefined entities.  Returns NULL or a description of the fault. */
static const char *xml_fault(const char *s)
{
    static char msg[256];
    char stack[64][64];
    int depth = 0, root_seen = 0;
    if (strncmp(s, "<?xml", 5) != 0)
        return "no XML declaration";
    s = strstr(s, "?>");
    if (!s)
        return "unterminated declaration";
    s += 2;
    while (*s) {
        if (*s == '&') {
            static const char *const ents[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
            int ok = 0;
            for (int k = 0; k < 5; k++)
                ok |= !strncmp(s, ents[k], strlen(ents[k]));
            if (!ok)
                return "bad entity";
            s++;
            continue;
        }
        if (*s != '<') {
            if (depth == 0 && !isspace((unsigned char)*s))
                return "text outside the root";
            s++;
            continue;
        }
        const char *end = strchr(s, '>');
        if (!end)
            return "unterminated tag";
        int closing = s[1] == '/', empty = end[-1] == '/';
        const char *n = s + 1 + closing;
        size_t len = strcspn(n, " \t\n/>");
        if (len == 0 || len >= 64)
            return "bad tag name";
        for (const char *q = n + len; q < end; q++)
            if (*q == '<')
                return "'<' inside a tag";
        size_t quotes = 0;
        for (const char *q = n + len; q < end; q++)
            quotes += *q == '"';
        if (quotes % 2)
            return "unbalanced quotes";
        if (closing) {
            if (depth == 0 || strncmp(stack[depth - 1], n, len) || stack[depth - 1][len]) {
                snprintf(msg, sizeof msg, "mismatched </%.*s>", (int)len, n);
                return msg;
            }
            depth--;
        } else if (!empty) {
            if (depth == 0 && root_seen++)
                return "two roots";
            if (depth == 64)
                return "too deep";
            memcpy(stack[depth], n, len);
            stack[depth++][len] = 0;
        }
        s = end + 1;
    }
    return depth ? "unclosed element" : NULL;
}

TEST(slicer_xml_wellformed_lists_parameters)
{
    tt_context *ctx = tt_context_create(NULL);
    char *xml;
    CHECK_OK(ctx, tt_slicer_xml(ctx, &xml));
    const char *fault = xml_fault(xml);
    CHECK_MSG(!fault, "XML not well-formed: %s", fault);
    CHECK(strstr(xml, "<executable>"));
    CHECK(strstr(xml, "<image>") && strstr(xml, "<index>0</index>"));
    CHECK(strstr(xml, "coordinateSystem=\"lps\""));
    CHECK(strstr(xml, "<geometry type=\"model\" fileExtensions=\".vtp\">"));
    CHECK(strstr(xml, "<longflag>surface</longflag>"));
    /* every Slicer parameter of the tables, booleans defaulting to true negated */
    for (const tt_stage *const *s = tt_stages(); *s; s++)
        for (const tt_param_def *d = (*s)->params; d->name; d++) {
            if (d->flags & TT_PARAM_NO_SLICER)
                continue;
            char flag[128], name[64];
            snprintf(name, sizeof name, "%s", d->name);
            for (char *c = name; *c; c++)
                *c = *c == '-' ? '_' : *c;
            /* booleans on in the Slicer module are offered as their no_ form */
            int neg = d->type == TT_PARAM_BOOL &&
                      (!strcmp(d->default_value, "true") || !strcmp(d->name, "caps"));
            snprintf(flag, sizeof flag, "<longflag>%s%s</longflag>", neg ? "no_" : "", name);
            CHECK_MSG(strstr(xml, flag), "missing %s", flag);
        }
    CHECK(strstr(xml, "<longflag>level</longflag>"));
    CHECK(strstr(xml, "<minimum>0</minimum>") && strstr(xml, "<maximum>10</maximum>"));
    CHECK(strstr(xml, "<element>diameter</element>"));
    CHECK(!strstr(xml, "<longflag>units</longflag>")); /* TT_PARAM_NO_SLICER */
    CHECK(xml_fault("<?xml version=\"1.0\"?><a><b></a></b>") != NULL); /* the checker bites */
    tt_free(ctx, xml);
    tt_context_destroy(ctx);
    return 0;
}

/* The tables repeat the library defaults for --help and Slicer; the stages
 * pass an option on only when it is set.  Both must tell the same story. */
TEST(stage_defaults_match_library)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_params *p; /* empty: every getter reads the table default */
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    tt_extract_options e;
    tt_extract_options_default(&e);
    CHECK_NEAR(tt_params_double(p, "radius-min"), e.radius_min_mm, 0);
    CHECK_NEAR(tt_params_double(p, "radius-max"), e.radius_max_mm, 0);
    CHECK_NEAR(tt_params_double(p, "spur-factor"), e.spur_factor, 0);
    CHECK_NEAR(tt_params_double(p, "min-branch"), e.min_branch_mm, 0);
    CHECK_EQ(tt_params_int(p, "max-trees"), e.max_trees);
    CHECK_EQ(tt_params_int(p, "threads") == 0 ? 2 : tt_params_int(p, "threads"),
             e.threads == 0 ? 2 : e.threads);
    CHECK_EQ(tt_params_bool(p, "vesselness"), e.use_vesselness);
    CHECK_EQ(tt_params_bool(p, "outer-wall"), e.outer_wall);
    CHECK(!e.has_seed && !tt_params_string(p, "seed"));
    CHECK(isnan(e.lumen_low_hu) && !tt_params_string(p, "lumen-low"));
    tt_prepare_options pr;
    tt_prepare_options_default(&pr);
    CHECK_NEAR(tt_params_double(p, "spacing-factor"), pr.spacing_factor, 0);
    CHECK_EQ(tt_params_bool(p, "smooth"), pr.smoothing);
    CHECK_EQ(tt_params_bool(p, "merge-joints"), pr.merge_joints);
    CHECK_EQ(tt_params_int(p, "verify-rounds"), pr.verify_rounds);
    tt_tile_options t;
    tt_tile_options_default(&t);
    CHECK_EQ(tt_params_bool(p, "caps"), t.caps);
    CHECK_EQ(tt_params_enum(p, "straightest"), (int)t.straightest);
    tt_subdivide_options s;
    tt_subdivide_options_default(&s);
    CHECK_EQ(tt_params_int(p, "level"), s.level);
    CHECK_EQ(tt_params_bool(p, "limit"), s.limit);
    CHECK_EQ(tt_params_enum(p, "fit") == 0 ? TT_FIT_IDEAL : TT_FIT_NONE, s.fit);
    tt_read_options r;
    tt_read_options_default(&r);
    CHECK_EQ(tt_params_enum(p, "modality") >= 2, r.any_modality);
    CHECK_EQ(tt_params_enum(p, "irregular"), r.refuse_irregular);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}
