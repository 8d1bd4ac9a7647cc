/* The test runner's contract (libuv style: one binary, a list of tests).
 * A test is `TEST(name) { ... return 0; }` in some tests/test_*.c and one line
 * `TT_TEST(name)` in the list file of its floor (list_mesher.h, ...). */
#ifndef TT_TEST_H
#define TT_TEST_H

#include <stdio.h>
#include <math.h>

#define TT_TEST_SKIP_CODE 77

#define TEST(name) int test_##name(void)

void tt_test_fail_(const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
int tt_test_skip_(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

#define CHECK(cond)                                                   \
    do {                                                              \
        if (!(cond)) {                                                \
            tt_test_fail_(__FILE__, __LINE__, "CHECK(%s)", #cond);    \
            return 1;                                                 \
        }                                                             \
    } while (0)

#define CHECK_MSG(cond, ...)                                          \
    do {                                                              \
        if (!(cond)) {                                                \
            tt_test_fail_(__FILE__, __LINE__, __VA_ARGS__);           \
            return 1;                                                 \
        }                                                             \
    } while (0)

#define CHECK_EQ(a, b)                                                          \
    do {                                                                        \
        long long a_ = (long long)(a), b_ = (long long)(b);                     \
        if (a_ != b_) {                                                         \
            tt_test_fail_(__FILE__, __LINE__, "%s == %s: %lld != %lld", #a, #b, \
                          a_, b_);                                              \
            return 1;                                                           \
        }                                                                       \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                           \
    do {                                                                                \
        double a_ = (double)(a), b_ = (double)(b);                                      \
        if (!(fabs(a_ - b_) <= (tol))) {                                                \
            tt_test_fail_(__FILE__, __LINE__, "%s ~ %s: %.9g vs %.9g (tol %g)", #a, #b, \
                          a_, b_, (double)(tol));                                       \
            return 1;                                                                   \
        }                                                                               \
    } while (0)

/* tt_status-returning call that must succeed; prints the context message. */
#define CHECK_OK(ctx, call)                                                        \
    do {                                                                           \
        int st_ = (int)(call);                                                     \
        if (st_ != 0) {                                                            \
            tt_test_fail_(__FILE__, __LINE__, "%s failed (%d): %s", #call, st_,    \
                          tt_context_message(ctx));                                \
            return 1;                                                              \
        }                                                                          \
    } while (0)

#define SKIP(...) return tt_test_skip_(__VA_ARGS__)

/* Path of ../shared/data/<rel> beside the checkout (or $TT_SHARED_DATA/<rel>)
 * if it exists, else NULL: then the test must SKIP.  Static buffer. */
const char *tt_test_shared(const char *rel);
/* A fresh empty directory for this test, removed by the runner afterwards
 * unless TT_TEST_KEEP=1.  Static buffer. */
const char *tt_test_tmpdir(void);
/* tt_test_tmpdir()/<name>, in one of 8 rotating static buffers (so a few
 * can be used in one call); aborts if the path does not fit. */
const char *tt_test_tmp(const char *name);
/* Run the built tubetree with `args`; stdout and stderr go to stdout.txt and
 * stderr.txt in the test's directory.  Returns the exit status. */
int tt_test_tubetree(const char *args);
/* 1 if the last tt_test_tubetree's stderr contains `what`, else prints it and returns 0. */
int tt_test_stderr_has(const char *what);
/* Path of a built program (bin dir), e.g. tt_test_bin("tubetree"). Static buffer. */
const char *tt_test_bin(const char *name);
/* Source tree path of <rel>. Static buffer. */
const char *tt_test_src(const char *rel);
/* Run a shell command, return its exit status (or -1); output goes to the log. */
int tt_test_run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* Read a whole file into a NUL-terminated malloc'ed buffer (NULL on error). */
char *tt_test_read_file(const char *path, size_t *size);
int tt_test_file_exists(const char *path);
/* Write n bytes (or a NUL-terminated text) to path: 1 on success, 0 on error. */
int tt_test_write_file(const char *path, const void *data, size_t n);
int tt_test_write_text(const char *path, const char *text);
/* A Y-shaped SWC tree (a root segment forking into two branches of radii
 * 1.4 and 1.2 mm), for the command-line tests. */
extern const char tt_test_y_swc[];

#endif
