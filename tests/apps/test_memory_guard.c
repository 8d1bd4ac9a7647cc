/* The memory guard (issue 15): a level whose faces would not fit (beyond
 * --max-faces, by default half this machine's memory at TT_BYTES_PER_FACE)
 * ends with exit 7 before preparation's verification subdivides, naming the
 * level and the estimate, and leaves neither OUTDIR nor OUTDIR.tmp-*.  (That
 * it is quick is a benchmark's matter: `time tubetree run ... --level 9`.) */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/modules.h"

#include <dirent.h>
#include <string.h>

/* Entries of the test's directory whose name starts with prefix. */
static int entries_with(const char *prefix)
{
    DIR *d = opendir(tt_test_tmpdir());
    if (!d)
        return -1;
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

static int refused_at_level9(const char *input, const char *extra)
{
    char args[8192];
    snprintf(args, sizeof args, "run %s -o %s --level 9 %s -q", input, tt_test_tmp("out"), extra);
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("level 9") && tt_test_stderr_has("faces") &&
          tt_test_stderr_has("GB"));
    CHECK(!tt_test_file_exists(tt_test_tmp("out")));
    CHECK_EQ(entries_with("out"), 0); /* no out.tmp-* either */
    return 0;
}

TEST(cli_memory_guard_refuses_level9_leaving_nothing)
{
    const char *swc = tt_test_src("tests/data/swc/liver_small.swc");
    /* 314 base quads: 8.2e7 faces at level 9, refused by an explicit cap */
    CHECK_EQ(refused_at_level9(swc, "--max-faces 20000000"), 0);
    /* and by the default, where the machine is smaller than 2 x 42 GB */
    const double faces9 = 314.0 * 262144.0;
    if ((double)tt_machine_max_faces() < faces9)
        CHECK_EQ(refused_at_level9(swc, ""), 0);
    else
        printf("this machine holds %.3g faces: the default allows level 9 here\n",
               (double)tt_machine_max_faces());
    /* the same tree at level 2 runs */
    char args[8192];
    snprintf(args, sizeof args, "run %s -o %s --level 2 --max-faces 20000000 -q", swc,
             tt_test_tmp("ok"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK(tt_test_file_exists(tt_test_tmp("ok/surface.vtp")));
    return 0;
}

/* The chest CTA: refused after extraction, before preparation verifies. */
TEST(cli_memory_guard_chest_cta_level9)
{
    const char *ct = tt_test_shared("chest-cta/ct.nii.gz");
    if (!ct)
        SKIP("../shared/data/chest-cta is absent");
    char in[4096];
    snprintf(in, sizeof in, "%s", ct);
    return refused_at_level9(in, "--max-faces 20000000");
}
