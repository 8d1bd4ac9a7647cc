/* SWC reading and writing: valid files in all their forms, every malformed
 * case with its status and a message naming the file and the line, limits,
 * the write -> read round trip and atomic output. */
#include "tt_test.h"
#include "tubetree/mesher.h"

#include <stdlib.h>
#include <string.h>

static const char *swc(const char *name)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s", tt_test_src("tests/data/swc/"));
    strncat(buf, name, sizeof buf - strlen(buf) - 1);
    return buf;
}

TEST(swc_valid_files)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_swc_read(ctx, swc("y_bifurcation.swc"), &t));
    CHECK_EQ(tt_tree_segment_count(t), 3);
    CHECK_EQ(tt_tree_component_count(t), 1);
    CHECK_EQ(tt_tree_section_count(t), 11); /* 9 points + 2 joint copies */
    CHECK_NEAR(tt_tree_sections(t)[10].r, 1.0, 0);
    tt_tree_destroy(t);

    CHECK_OK(ctx, tt_swc_read(ctx, swc("trifurcation.swc"), &t));
    CHECK_EQ(tt_tree_segment_count(t), 4);
    CHECK_EQ(tt_tree_segments(t)[3].parent, 0);
    tt_tree_destroy(t);

    /* CRLF, tabs, comments (also after the fields), int64 and negative ids,
     * parents after their children, no final newline */
    CHECK_OK(ctx, tt_swc_read(ctx, swc("crlf_unordered.swc"), &t));
    CHECK_EQ(tt_tree_segment_count(t), 3);
    CHECK_EQ(tt_tree_component_count(t), 1);
    const tt_segment *s = tt_tree_segments(t);
    const tt_section *x = tt_tree_sections(t);
    CHECK_EQ(s[0].count, 3);
    CHECK_EQ(s[0].source_id, 30);
    CHECK_NEAR(x[s[0].first].r, 2, 0);
    CHECK_EQ(s[1].source_id, -8); /* children in file order: -7 before 41 */
    CHECK_EQ(s[2].source_id, 42);
    CHECK_NEAR(x[s[1].first + 2].r, 0.5, 0);
    CHECK_NEAR(x[s[1].first + 1].c[0], 3, 0);
    tt_tree_destroy(t);
    CHECK_EQ(tt_warning_count(ctx), 0);
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_several_roots_are_components)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_swc_read(ctx, swc("two_roots.swc"), &t));
    CHECK_EQ(tt_tree_component_count(t), 2);
    CHECK_EQ(tt_tree_segment_count(t), 2);
    CHECK_EQ(tt_tree_segments(t)[0].component, 0);
    CHECK_EQ(tt_tree_segments(t)[1].component, 1);
    CHECK_EQ(tt_tree_segments(t)[1].count, 2);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_table1_ds1)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_swc_read(ctx, swc("table1_ds1.swc"), &t));
    CHECK_EQ(tt_tree_segment_count(t), 3);  /* n */
    CHECK_EQ(tt_tree_section_count(t), 15); /* sum m */
    CHECK_EQ(tt_tree_slab_count(t), 12);    /* S */
    for (int i = 0; i < 3; i++)
        CHECK_EQ(tt_tree_segments(t)[i].count, 5);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

typedef struct bad_case {
    const char *file;
    tt_status status;
    int line;          /* expected in the message as "file:LINE:", 0 = no line */
    const char *words; /* expected in the message */
} bad_case;

static const bad_case bad_cases[] = {
    {"broken_nonnumeric.swc", TT_ERR_PARSE, 2, "x 'abc' is not a number"},
    {"broken_missing_field.swc", TT_ERR_PARSE, 2, "'parent' is missing"},
    {"broken_extra_field.swc", TT_ERR_PARSE, 2, "unexpected text 'garbage'"},
    {"broken_missing_parent.swc", TT_ERR_TOPOLOGY, 3, "parent 17 of point 3 does not exist"},
    {"broken_duplicate_id.swc", TT_ERR_TOPOLOGY, 3, "duplicate id 2 (first on line 2)"},
    {"broken_cycle.swc", TT_ERR_TOPOLOGY, 3, "cycle"},
    {"broken_self_parent.swc", TT_ERR_TOPOLOGY, 3, "point 3 is its own parent"},
    {"broken_radius_zero.swc", TT_ERR_INVALID, 2, "radius 0 is not > 0"},
    {"broken_radius_negative.swc", TT_ERR_INVALID, 3, "radius -0.5 is not > 0"},
    {"broken_radius_nan.swc", TT_ERR_INVALID, 2, "radius 'nan' is not finite"},
    {"broken_coord_inf.swc", TT_ERR_INVALID, 2, "x 'inf' is not finite"},
    {"broken_coord_1e30.swc", TT_ERR_INVALID, 3, "x 1e+30 is beyond the bound"},
    {"broken_coord_overflow.swc", TT_ERR_INVALID, 2, "y '1e999' is not finite"},
    {"broken_id_float.swc", TT_ERR_PARSE, 2, "id '2.5' is not an integer"},
    {"broken_id_range.swc", TT_ERR_PARSE, 2, "64-bit"},
    {"broken_lonely_root.swc", TT_ERR_INVALID, 3, "neither parent nor children"},
    {"broken_binary.swc", TT_ERR_PARSE, 3, "binary data"},
    {"broken_empty.swc", TT_ERR_PARSE, 0, "empty: no point lines in 0 lines"},
    {"broken_only_comments.swc", TT_ERR_PARSE, 0, "empty: no point lines in 3 lines"},
};

TEST(swc_malformed_files)
{
    tt_context *ctx = tt_context_create(NULL);
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *c = &bad_cases[i];
        const char *path = swc(c->file);
        tt_tree *t = (tt_tree *)1;
        tt_status st = tt_swc_read(ctx, path, &t);
        const char *msg = tt_context_message(ctx);
        CHECK_MSG(st == c->status, "%s: status %s, expected %s (%s)", c->file, tt_status_name(st),
                  tt_status_name(c->status), msg);
        CHECK_MSG(t == NULL, "%s: *out not NULL after an error", c->file);
        char where[4200];
        if (c->line)
            snprintf(where, sizeof where, "%s:%d: ", path, c->line);
        else
            snprintf(where, sizeof where, "%s: ", path);
        CHECK_MSG(strncmp(msg, where, strlen(where)) == 0, "%s: message '%s' does not start with '%s'",
                  c->file, msg, where);
        CHECK_MSG(strstr(msg, c->words), "%s: message '%s' lacks '%s'", c->file, msg, c->words);
    }
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_parse_from_memory_errors)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    /* a cycle not reachable from the root: the message names a line of it */
    const char *cyc = "1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n\n10 0 0 0 2 1 11\n11 0 0 0 3 1 10\n";
    CHECK_EQ(tt_swc_parse(ctx, "mem.swc", cyc, strlen(cyc), &t), TT_ERR_TOPOLOGY);
    CHECK(strstr(tt_context_message(ctx), "mem.swc:4: ") == tt_context_message(ctx) ||
          strstr(tt_context_message(ctx), "mem.swc:5: ") == tt_context_message(ctx));
    CHECK(strstr(tt_context_message(ctx), "cycle"));
    /* id -1 is reserved */
    const char *neg = "-1 0 0 0 0 1 -1\n";
    CHECK_EQ(tt_swc_parse(ctx, "m", neg, strlen(neg), &t), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "m:1: id -1 is reserved"));
    /* a NUL inside a line, memory source */
    const char nul[] = "1 0 0 0 0 1 -1\n2 0 0\0 0 5 1 1\n";
    CHECK_EQ(tt_swc_parse(ctx, "m", nul, sizeof nul - 1, &t), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "m:2: binary data"));
    /* a root with two children is re-rooted with a warning, not refused */
    const char *two = "1 0 0 0 0 1 -1\n2 0 1 0 0 1 1\n3 0 -1 0 0 1 1\n";
    CHECK_OK(ctx, tt_swc_parse(ctx, "m", two, strlen(two), &t));
    CHECK_EQ(tt_tree_segment_count(t), 1);
    CHECK_EQ(tt_warning_count(ctx), 1);
    tt_tree_destroy(t);
    /* a line longer than the line limit is refused without reading it whole */
    size_t n = ((size_t)1 << 20) + 100;
    char *big = malloc(n);
    CHECK(big);
    memset(big, '1', n);
    CHECK_EQ(tt_swc_parse(ctx, "big", big, n, &t), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "big:1: line longer than"));
    free(big);
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_node_limit)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 10);
    char text[2048] = "# header\n1 0 0 0 0 1 -1\n";
    for (int i = 2; i <= 20; i++) {
        char l[64];
        snprintf(l, sizeof l, "%d 0 0 0 %d 1 %d\n", i, i, i - 1);
        strcat(text, l);
    }
    tt_tree *t = NULL;
    CHECK_EQ(tt_swc_parse(ctx, "lim.swc", text, strlen(text), &t), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "lim.swc:12: more than 10 points"));
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 20);
    CHECK_OK(ctx, tt_swc_parse(ctx, "lim.swc", text, strlen(text), &t));
    CHECK_EQ(tt_tree_section_count(t), 20);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

static int same_tree(const tt_tree *a, const tt_tree *b)
{
    if (tt_tree_segment_count(a) != tt_tree_segment_count(b) ||
        tt_tree_section_count(a) != tt_tree_section_count(b) ||
        tt_tree_component_count(a) != tt_tree_component_count(b))
        return 0;
    for (size_t i = 0; i < tt_tree_segment_count(a); i++) {
        const tt_segment *x = &tt_tree_segments(a)[i], *y = &tt_tree_segments(b)[i];
        if (x->parent != y->parent || x->first != y->first || x->count != y->count ||
            x->component != y->component)
            return 0;
    }
    return memcmp(tt_tree_sections(a), tt_tree_sections(b),
                  tt_tree_section_count(a) * sizeof(tt_section)) == 0;
}

TEST(swc_write_read_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    const char *dir = tt_test_tmpdir();
    char out[4200];
    snprintf(out, sizeof out, "%s/rt.swc", dir);
    const char *files[] = {"y_bifurcation.swc", "trifurcation.swc", "crlf_unordered.swc",
                           "two_roots.swc", "table1_ds1.swc", "liver_small.swc"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        tt_tree *a = NULL, *b = NULL;
        CHECK_OK(ctx, tt_swc_read(ctx, swc(files[i]), &a));
        CHECK_OK(ctx, tt_swc_write(ctx, a, out, "round trip\nsecond line"));
        CHECK_OK(ctx, tt_swc_read(ctx, out, &b));
        CHECK_MSG(same_tree(a, b), "%s: the tree changed on a write/read round trip", files[i]);
        tt_tree_destroy(a);
        tt_tree_destroy(b);
    }
    /* values that need all 17 digits, and the header comments */
    tt_tree *t = NULL, *u = NULL;
    tt_section sec[3] = {{{0.1, 1.0 / 3, -2e-7}, 0.7}, {{1e5 / 7, 3.14159265358979, 0}, 1.0 / 9},
                         {{-123.456, 1e-300, 5}, 2.5}};
    CHECK_OK(ctx, tt_tree_create(ctx, &t));
    CHECK_OK(ctx, tt_tree_add_segment(ctx, t, -1, 3, sec, NULL));
    CHECK_OK(ctx, tt_swc_write(ctx, t, out, "made by a test"));
    CHECK_OK(ctx, tt_swc_read(ctx, out, &u));
    CHECK(same_tree(t, u));
    char *text = tt_test_read_file(out, NULL);
    CHECK(text);
    CHECK(strncmp(text, "# tubetree", 10) == 0);
    CHECK(strstr(text, "\n# made by a test\n"));
    CHECK(strstr(text, "\n1 0 0.1 ")); /* shortest form, not 0.10000000000000001 */
    free(text);
    tt_tree_destroy(t);
    tt_tree_destroy(u);
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_example_tree)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_example(ctx, &t));
    CHECK_EQ(tt_tree_segment_count(t), 13);
    CHECK_EQ(tt_tree_component_count(t), 1);
    /* one bifurcation and two trifurcations, then two bifurcations */
    int children[13] = {0};
    const tt_segment *s = tt_tree_segments(t);
    for (size_t i = 0; i < 13; i++)
        if (s[i].parent >= 0)
            children[s[i].parent]++;
    CHECK_EQ(children[0], 2);
    CHECK_EQ(children[1], 3);
    CHECK_EQ(children[2], 3);
    double rmin = 1e9, rmax = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); i++) {
        double r = tt_tree_sections(t)[i].r;
        rmin = r < rmin ? r : rmin;
        rmax = r > rmax ? r : rmax;
    }
    CHECK_NEAR(rmin, 1, 0);
    CHECK_NEAR(rmax, 8, 0);
    /* the shipped liver_small.swc is this tree (in the segment order of a read) */
    tt_tree *f = NULL, *g = NULL;
    char out[4200];
    snprintf(out, sizeof out, "%s/example.swc", tt_test_tmpdir());
    CHECK_OK(ctx, tt_swc_write(ctx, t, out, NULL));
    CHECK_OK(ctx, tt_swc_read(ctx, out, &g));
    CHECK_OK(ctx, tt_swc_read(ctx, swc("liver_small.swc"), &f));
    CHECK(same_tree(g, f));
    tt_tree_destroy(f);
    tt_tree_destroy(g);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

TEST(swc_failed_write_leaves_nothing)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_tree_example(ctx, &t));
    char out[4200];
    snprintf(out, sizeof out, "%s/missing-dir/x.swc", tt_test_tmpdir());
    CHECK_EQ(tt_swc_write(ctx, t, out, NULL), TT_ERR_IO);
    CHECK(strstr(tt_context_message(ctx), "missing-dir/x.swc: cannot create"));
    /* over the output limit: refused, and neither the file nor a temp file stays */
    snprintf(out, sizeof out, "%s/limited.swc", tt_test_tmpdir());
    tt_context_set_limit(ctx, TT_LIMIT_OUTPUT_BYTES, 100);
    CHECK_EQ(tt_swc_write(ctx, t, out, NULL), TT_ERR_LIMIT);
    CHECK(!tt_test_file_exists(out));
    CHECK_EQ(tt_test_run("test -z \"$(ls -A '%s')\"", tt_test_tmpdir()), 0);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A comb 10^6 joints deep (every point of a long line has a one-point side
 * branch, given leaves first) and a joint with 100 children: no recursion,
 * no quadratic work. */
TEST(swc_deep_comb_and_wide_joint)
{
    tt_context *ctx = tt_context_create(NULL);
    const long joints = 1000000;
    size_t cap = (size_t)(2 * joints + 4) * 48, len = 0;
    char *text = malloc(cap);
    CHECK(text);
    for (long i = joints + 1; i >= 2; i--) /* side leaves, ids -2 .. -(J+1), before their parents */
        len += (size_t)snprintf(text + len, cap - len, "%ld 0 1 0 %.1f 0.5 %ld\n", -i, i * 0.1, i);
    for (long i = 1; i <= joints + 2; i++) /* the line 1 .. J+2 */
        len += (size_t)snprintf(text + len, cap - len, "%ld 0 0 0 %.1f 1 %ld\n", i, i * 0.1,
                                i == 1 ? -1L : i - 1);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_swc_parse(ctx, "comb.swc", text, len, &t));
    /* root segment 1-2, then per joint one side branch and one line piece */
    CHECK_EQ(tt_tree_segment_count(t), 1 + 2 * joints);
    CHECK_EQ(tt_tree_component_count(t), 1);
    tt_tree_destroy(t);
    free(text);

    char wide[8192] = "1 0 0 0 0 2 -1\n2 0 0 0 5 2 1\n";
    for (int k = 0; k < 100; k++) {
        char l[64];
        snprintf(l, sizeof l, "%d 0 %g %g 9 0.3 2\n", 100 + k, cos(k * 0.0628), sin(k * 0.0628));
        strcat(wide, l);
    }
    CHECK_OK(ctx, tt_swc_parse(ctx, "wide.swc", wide, strlen(wide), &t));
    CHECK_EQ(tt_tree_segment_count(t), 101);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
