/* One test binary, a list of tests (libuv style).
 *   tt_tests            run all tests, print "N passed, N failed, N skipped"
 *   tt_tests NAME...    run the named tests (ctest runs one per process)
 *   tt_tests --list     print the names */
#define _XOPEN_SOURCE 700
#include "tt_test.h"

#include <errno.h>
#include <ftw.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define TT_TEST(name) int test_##name(void);
#include "test_lists.h"
#undef TT_TEST

typedef struct {
    const char *name;
    int (*fn)(void);
} entry;

static const entry tests[] = {
#define TT_TEST(name) {#name, test_##name},
#include "test_lists.h"
#undef TT_TEST
};

static char tmpdir[4096];

void tt_test_fail_(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s:%d: ", file, line);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int tt_test_skip_(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "SKIPPED: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return TT_TEST_SKIP_CODE;
}

const char *tt_test_shared(const char *rel)
{
    static char buf[4096];
    const char *env = getenv("TT_SHARED_DATA");
    if (env && *env)
        snprintf(buf, sizeof buf, "%s/%s", env, rel);
    else
        snprintf(buf, sizeof buf, "%s/../shared/data/%s", TT_SOURCE_DIR, rel);
    struct stat sb;
    return stat(buf, &sb) == 0 ? buf : NULL;
}

const char *tt_test_src(const char *rel)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/%s", TT_SOURCE_DIR, rel);
    return buf;
}

const char *tt_test_bin(const char *name)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/%s", TT_BIN_DIR, name);
    return buf;
}

const char *tt_test_tmpdir(void)
{
    if (!tmpdir[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(tmpdir, sizeof tmpdir, "%s/tt-test-XXXXXX", base && *base ? base : "/tmp");
        if (!mkdtemp(tmpdir)) {
            perror("mkdtemp");
            exit(2);
        }
    }
    return tmpdir;
}

const char tt_test_y_swc[] = "# test tree\n"
                             "1 1 0 0 0 2.0 -1\n"
                             "2 1 0 0 6 2.0 1\n"
                             "3 1 0 0 12 2.0 2\n"
                             "4 1 4 0 18 1.4 3\n"
                             "5 1 8 0 24 1.4 4\n"
                             "6 1 -4 0 18 1.2 3\n"
                             "7 1 -8 0 24 1.2 6\n";

const char *tt_test_tmp(const char *name)
{
    static char buf[8][4096];
    static int k;
    k = (k + 1) % 8;
    if ((size_t)snprintf(buf[k], sizeof buf[k], "%s/%s", tt_test_tmpdir(), name) >= sizeof buf[k])
        abort();
    return buf[k];
}

int tt_test_write_file(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    int ok = fwrite(data, 1, n, f) == n;
    return fclose(f) == 0 && ok;
}

int tt_test_write_text(const char *path, const char *text)
{
    return tt_test_write_file(path, text, strlen(text));
}

int tt_test_tubetree(const char *args)
{
    return tt_test_run("%s %s >%s 2>%s", tt_test_bin("tubetree"), args, tt_test_tmp("stdout.txt"),
                       tt_test_tmp("stderr.txt"));
}

int tt_test_stderr_has(const char *what)
{
    char *e = tt_test_read_file(tt_test_tmp("stderr.txt"), NULL);
    int ok = e && strstr(e, what);
    if (!ok)
        fprintf(stderr, "stderr lacks '%s': %s\n", what, e ? e : "(none)");
    free(e);
    return ok;
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

static void cleanup_tmpdir(void)
{
    if (tmpdir[0] && !getenv("TT_TEST_KEEP"))
        nftw(tmpdir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    tmpdir[0] = 0;
}

int tt_test_run(const char *fmt, ...)
{
    char cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    fprintf(stderr, "+ %s\n", cmd);
    fflush(stderr);
    int rc = system(cmd);
    if (rc == -1)
        return -1;
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

char *tt_test_read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *b = malloc(cap + 1);
    size_t r;
    while (b && (r = fread(b + n, 1, cap - n, f)) > 0) {
        n += r;
        if (n == cap) {
            char *nb = realloc(b, 2 * cap + 1);
            if (!nb) {
                free(b);
                b = NULL;
                break;
            }
            b = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (!b)
        return NULL;
    b[n] = 0;
    if (size)
        *size = n;
    return b;
}

int tt_test_file_exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

static int run_one(const entry *e)
{
    int rc = e->fn();
    cleanup_tmpdir();
    return rc;
}

int main(int argc, char **argv)
{
    size_t n = sizeof tests / sizeof tests[0];
    if (argc == 2 && strcmp(argv[1], "--list") == 0) {
        for (size_t i = 0; i < n; i++)
            printf("%s\n", tests[i].name);
        return 0;
    }
    int passed = 0, failed = 0, skipped = 0;
    for (size_t i = 0; i < n; i++) {
        int wanted = argc < 2;
        for (int a = 1; a < argc && !wanted; a++)
            wanted = strcmp(argv[a], tests[i].name) == 0;
        if (!wanted)
            continue;
        int rc = run_one(&tests[i]);
        if (rc == 0)
            passed++;
        else if (rc == TT_TEST_SKIP_CODE)
            skipped++;
        else {
            failed++;
            fprintf(stderr, "FAILED: %s\n", tests[i].name);
        }
    }
    if (passed + failed + skipped == 0) {
        fprintf(stderr, "no test matched\n");
        return 2;
    }
    if (argc == 2) /* one test per process (ctest): exit code is the verdict */
        return failed ? 1 : (skipped ? TT_TEST_SKIP_CODE : 0);
    printf("%d passed, %d failed, %d skipped\n", passed, failed, skipped);
    return failed ? 1 : 0;
}
