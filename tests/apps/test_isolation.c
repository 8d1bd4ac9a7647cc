/* Issue 16: no file takes the command line down, and no failure leaves
 * anything behind.
 * - The CLI runs the third-party readers (ITK/GDCM, VTK) in a child
 *   process: a reader that crashes, aborts, hangs or exhausts its memory
 *   ends with exit 3, a message naming the file and no output.  The faults
 *   are made by the test-only TUBETREE_TEST_READER_FAULT, honoured in the
 *   child only (the pre-checks refuse every known crashing file before the
 *   reader runs, so no real one is left to feed it).
 * - The temporaries of a run killed by SIGKILL or for memory carry its pid;
 *   the next run with the same output removes those of dead processes. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/modules.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* ASan turns a SIGSEGV into an abort (abort_on_error=1) */
#if defined(__SANITIZE_ADDRESS__)
#define SEGV_SAYS "reader crashed on this file (signal "
#else
#define SEGV_SAYS "reader crashed on this file (signal 11); the file is damaged or not a supported"
#endif

static const struct {
    const char *fault, *says;
} faults[] = {
    {"segv", SEGV_SAYS},
    {"abort", "reader crashed on this file (signal 6)"},
    {"hang", "reader did not finish within 2 s on this file (it hangs)"},
    {"memory", "reader ran out of its memory limit"},
};

TEST(cli_reader_faults_in_the_child_end_with_exit_3)
{
    tt_isolation iso;
    tt_isolation_get(&iso);
    CHECK(!iso.enabled); /* the library default: in process */
    char args[8192], want[512];
    const char *vtp = tt_test_src("tests/fuzz/corpus/vtp_read/y_bifurcation.vtp");
    CHECK(tt_test_write_text(tt_test_tmp("ct.nii.gz"), "not read: the fault comes first"));
    CHECK(mkdir(tt_test_tmp("study"), 0755) == 0);
    CHECK(tt_test_write_text(tt_test_tmp("study/IM0001.dcm"), "not read either"));
    setenv("TUBETREE_READ_TIMEOUT", "2", 1);
    for (size_t i = 0; i < sizeof faults / sizeof faults[0]; ++i) {
        setenv("TUBETREE_TEST_READER_FAULT", faults[i].fault, 1);
        /* VTK: centerlines (mesh), a mesh (check) */
        snprintf(args, sizeof args, "mesh %s -o %s -q", vtp, tt_test_tmp("m.ply"));
        CHECK_EQ(tt_test_tubetree(args), 3);
        snprintf(want, sizeof want, "y_bifurcation.vtp: the VTK %s", faults[i].says);
        CHECK(tt_test_stderr_has(want));
        CHECK(tt_test_stderr_has("VTK XML PolyData file") || !strcmp(faults[i].fault, "memory"));
        CHECK(!tt_test_file_exists(tt_test_tmp("m.ply")));
        snprintf(args, sizeof args, "check %s", vtp);
        CHECK_EQ(tt_test_tubetree(args), 3);
        CHECK(tt_test_stderr_has("y_bifurcation.vtp: the VTK reader"));
        /* ITK: a volume file given to run: no output directory, no temporary */
        snprintf(args, sizeof args, "run %s -o %s -q", tt_test_tmp("ct.nii.gz"), tt_test_tmp("out"));
        CHECK_EQ(tt_test_tubetree(args), 3);
        snprintf(want, sizeof want, "ct.nii.gz: the ITK %s", faults[i].says);
        CHECK(tt_test_stderr_has(want));
        CHECK(!tt_test_file_exists(tt_test_tmp("out")));
        CHECK_EQ(tt_test_run("ls -d %s.* 2>/dev/null | grep -q .", tt_test_tmp("out")), 1);
        /* GDCM: a study folder */
        snprintf(args, sizeof args, "extract %s -o %s -q", tt_test_tmp("study"), tt_test_tmp("t.swc"));
        CHECK_EQ(tt_test_tubetree(args), 3);
        snprintf(want, sizeof want, "study: the DICOM (GDCM) %s", faults[i].says);
        CHECK(tt_test_stderr_has(want));
        CHECK(!tt_test_file_exists(tt_test_tmp("t.swc")));
    }
    /* without a fault the isolated read works (the result comes back) */
    unsetenv("TUBETREE_TEST_READER_FAULT");
    snprintf(args, sizeof args, "mesh %s -o %s -q", vtp, tt_test_tmp("m.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK(tt_test_file_exists(tt_test_tmp("m.ply")));
    /* the hook lives in the child only: in process (TUBETREE_IN_PROCESS=1,
     * the library's default) it does nothing */
    setenv("TUBETREE_TEST_READER_FAULT", "segv", 1);
    setenv("TUBETREE_IN_PROCESS", "1", 1);
    snprintf(args, sizeof args, "mesh %s -o %s -q", vtp, tt_test_tmp("m2.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    unsetenv("TUBETREE_IN_PROCESS");
    unsetenv("TUBETREE_TEST_READER_FAULT");
    unsetenv("TUBETREE_READ_TIMEOUT");
    return 0;
}

/* A pid that no process has: a child that has exited and been reaped. */
static long dead_pid(void)
{
    pid_t p = fork();
    if (p == 0)
        _exit(0);
    int status;
    waitpid(p, &status, 0);
    return (long)p;
}

TEST(cli_next_run_clears_temporaries_of_killed_runs)
{
    char args[8192], p[4096];
    long dead = dead_pid(), live = (long)getpid();
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    /* a run killed while building its output directory (tt_run's and the
     * CLI's "OUTDIR.tmp-<pid>-XXXXXX") and one still running */
    snprintf(p, sizeof p, "out.tmp-%ld-aB3xYz", dead);
    CHECK(mkdir(tt_test_tmp(p), 0755) == 0);
    snprintf(p, sizeof p, "out.tmp-%ld-aB3xYz/surface.vtp", dead);
    CHECK(tt_test_write_text(tt_test_tmp(p), "partial"));
    snprintf(p, sizeof p, "out.tmp-%ld-Qq0000", live);
    CHECK(mkdir(tt_test_tmp(p), 0755) == 0);
    /* a file of a killed writer (tt_temp_path's "<stem>.tmp-<pid>-<n><ext>") */
    snprintf(p, sizeof p, "m.tmp-%ld-0.ply", dead);
    CHECK(tt_test_write_text(tt_test_tmp(p), "partial"));
    /* a user's file of a similar name is not ours */
    CHECK(tt_test_write_text(tt_test_tmp("out.tmp-notes.txt"), "mine"));

    snprintf(args, sizeof args, "run %s -o %s --level 1 -q", tt_test_tmp("y.swc"), tt_test_tmp("out"));
    int rc = tt_test_tubetree(args);
    if (rc == 8)
        SKIP("a stage is not in this build yet");
    CHECK_EQ(rc, 0);
    CHECK(tt_test_file_exists(tt_test_tmp("out/report.json")));
    snprintf(p, sizeof p, "out.tmp-%ld-aB3xYz", dead);
    CHECK_MSG(!tt_test_file_exists(tt_test_tmp(p)), "%s left behind", p);
    snprintf(p, sizeof p, "out.tmp-%ld-Qq0000", live);
    CHECK_MSG(tt_test_file_exists(tt_test_tmp(p)), "%s of a live process removed", p);
    CHECK(tt_test_file_exists(tt_test_tmp("out.tmp-notes.txt")));

    snprintf(args, sizeof args, "mesh %s -o %s -q", tt_test_tmp("y.swc"), tt_test_tmp("m.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    snprintf(p, sizeof p, "m.tmp-%ld-0.ply", dead);
    CHECK_MSG(!tt_test_file_exists(tt_test_tmp(p)), "%s left behind", p);

    /* killed between moving the old output aside and the new one in: the
     * old one is put back, then replaced (--force) */
    snprintf(p, sizeof p, "out.old-%ld-Zz9999", dead);
    CHECK(rename(tt_test_tmp("out"), tt_test_tmp(p)) == 0);
    snprintf(args, sizeof args, "run %s -o %s --level 1 -q", tt_test_tmp("y.swc"), tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 11); /* the old output is back: it exists */
    CHECK(tt_test_file_exists(tt_test_tmp("out/report.json")));
    CHECK(!tt_test_file_exists(tt_test_tmp(p)));
    snprintf(args, sizeof args, "run %s -o %s --level 1 -q --force", tt_test_tmp("y.swc"),
             tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK_EQ(tt_test_run("ls -d %s.* 2>/dev/null | grep -v notes | grep -v Qq0000 | grep -q .",
                         tt_test_tmp("out")), 1);
    return 0;
}
