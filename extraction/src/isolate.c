/* Third-party readers in a child process (extraction.h, "isolation"): the
 * child does the read and writes its result into an anonymous memory file;
 * the parent waits with a time limit and maps a crash, an abort, a hang or
 * a memory blow-up of the reader to TT_ERR_PARSE naming the file.
 *
 * The memory file: a header (magic, offset of the trailer), the result as
 * the reader's own serialisation, the trailer (status, message, warnings). */
#define _GNU_SOURCE
#include "tubetree/extraction.h"

#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define TT_ASAN_ 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TT_ASAN_ 1
#endif
#endif

#define MAGIC "TTISO\x01\0\0"
#define HEADER 16 /* magic[8], trailer offset (uint64) */

/* The process-wide choice (see tt_isolation_set: fork is a decision of the
 * whole program, not of one context). */
static tt_isolation isolation;

void tt_isolation_set(const tt_isolation *iso)
{
    static const tt_isolation off;
    isolation = iso ? *iso : off;
}

void tt_isolation_get(tt_isolation *out) { *out = isolation; }

int tt_isolated_enabled_(void) { return isolation.enabled != 0; }

tt_status tt_fd_write_(tt_context *ctx, int fd, const void *p, size_t n)
{
    const char *c = p;
    while (n) {
        ssize_t w = write(fd, c, n > ((size_t)1 << 30) ? (size_t)1 << 30 : n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return tt_error(ctx, TT_ERR_IO, "reader child: cannot pass the result (%s)",
                            strerror(errno));
        c += w;
        n -= (size_t)w;
    }
    return TT_OK;
}

tt_status tt_fd_read_(tt_context *ctx, int fd, void *p, size_t n)
{
    char *c = p;
    while (n) {
        ssize_t r = read(fd, c, n > ((size_t)1 << 30) ? (size_t)1 << 30 : n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            return tt_error(ctx, TT_ERR_INTERNAL, "reader child: its result is truncated");
        c += r;
        n -= (size_t)r;
    }
    return TT_OK;
}

tt_status tt_fd_write_mesh_(tt_context *ctx, int fd, const tt_mesh *m)
{
    uint64_t h[4] = {m->point_count, m->face_count, m->face_size, m->normals != NULL};
    tt_status st = tt_fd_write_(ctx, fd, h, sizeof h);
    if (!st)
        st = tt_fd_write_(ctx, fd, m->points, 3 * m->point_count * sizeof(double));
    if (!st)
        st = tt_fd_write_(ctx, fd, m->faces, m->face_size * m->face_count * sizeof(uint32_t));
    if (!st && m->normals)
        st = tt_fd_write_(ctx, fd, m->normals, 3 * m->point_count * sizeof(float));
    return st;
}

tt_status tt_fd_read_mesh_(tt_context *ctx, int fd, const char *path, tt_mesh *out)
{
    uint64_t h[4];
    tt_status st = tt_fd_read_(ctx, fd, h, sizeof h);
    if (st)
        return st;
    if (h[2] != 3 && h[2] != 4)
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: reader child: corrupt mesh", path);
    tt_mesh_free(out);
    st = tt_mesh_reserve(ctx, out, (size_t)h[0], (size_t)h[1], (unsigned)h[2], h[3] != 0, 0);
    if (!st)
        st = tt_fd_read_(ctx, fd, out->points, 3 * (size_t)h[0] * sizeof(double));
    if (!st)
        st = tt_fd_read_(ctx, fd, out->faces, (size_t)(h[2] * h[1]) * sizeof(uint32_t));
    if (!st && h[3])
        st = tt_fd_read_(ctx, fd, out->normals, 3 * (size_t)h[0] * sizeof(float));
    if (st) {
        tt_mesh_free(out);
        return st;
    }
    out->point_count = (size_t)h[0];
    out->face_count = (size_t)h[1];
    return TT_OK;
}

static int memory_file(void)
{
#ifdef MFD_CLOEXEC
    int fd = memfd_create("tubetree-read", MFD_CLOEXEC);
    if (fd >= 0)
        return fd;
#endif
    FILE *f = tmpfile(); /* an unlinked file: gone when closed */
    int fd2 = f ? dup(fileno(f)) : -1;
    if (f)
        fclose(f);
    return fd2;
}

static uint64_t memory_limit(void)
{
    if (isolation.memory_bytes)
        return isolation.memory_bytes;
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? (uint64_t)pages * (uint64_t)size : 0;
}

/* Test-only faults (TUBETREE_TEST_READER_FAULT, honoured only here, in the
 * child): make the reader crash, abort, hang or exhaust its memory. */
static tt_status test_fault(tt_context *ctx)
{
    const char *f = getenv("TUBETREE_TEST_READER_FAULT");
    if (!f || !*f)
        return TT_OK;
    if (!strcmp(f, "segv"))
        raise(SIGSEGV);
    else if (!strcmp(f, "abort"))
        abort();
    else if (!strcmp(f, "hang"))
        for (;;)
            pause();
    else if (!strcmp(f, "memory")) {
#ifdef TT_ASAN_
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory"); /* no RLIMIT_AS under ASan */
#endif
        struct rlimit rl = {(rlim_t)1 << 30, (rlim_t)1 << 30};
        setrlimit(RLIMIT_AS, &rl);
        for (size_t got = 0; got < ((size_t)1 << 46); got += (size_t)1 << 28) {
            /* address space counts, touched or not */
            if (!malloc((size_t)1 << 28))
                return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
        }
    }
    return TT_OK;
}

static void put_text(tt_context *ctx, int fd, const char *s)
{
    uint32_t n = (uint32_t)strlen(s);
    if (!tt_fd_write_(ctx, fd, &n, sizeof n))
        tt_fd_write_(ctx, fd, s, n);
}

/* The child: limits, the read, the trailer; never returns. */
static void child_main(tt_context *ctx, int fd, int alive, tt_isolated_fn_ run, void *arg,
                       uint64_t limit)
{
    (void)alive; /* held open until exit: the parent sees the end of the pipe */
#ifndef TT_ASAN_
    if (limit) {
        struct rlimit rl = {(rlim_t)limit, (rlim_t)limit};
        setrlimit(RLIMIT_AS, &rl);
    }
#else
    (void)limit; /* ASan reserves terabytes of address space */
#endif
    size_t warned = tt_warning_count(ctx);
    tt_status st = lseek(fd, HEADER, SEEK_SET) == HEADER ? TT_OK
                                                          : tt_error(ctx, TT_ERR_IO, "lseek");
    if (!st)
        st = test_fault(ctx);
    if (!st)
        st = run(ctx, arg, fd);
    off_t at = lseek(fd, 0, SEEK_CUR);
    int32_t s32 = (int32_t)st;
    uint32_t nw = (uint32_t)(tt_warning_count(ctx) - warned);
    if (at < 0 || tt_fd_write_(ctx, fd, &s32, sizeof s32))
        _exit(120);
    put_text(ctx, fd, st ? tt_context_message(ctx) : "");
    if (tt_fd_write_(ctx, fd, &nw, sizeof nw))
        _exit(120);
    for (uint32_t i = 0; i < nw; ++i)
        put_text(ctx, fd, tt_warning(ctx, warned + i));
    unsigned char h[HEADER];
    uint64_t a = (uint64_t)at;
    memcpy(h, MAGIC, 8);
    memcpy(h + 8, &a, 8);
    _exit(pwrite(fd, h, HEADER, 0) == HEADER ? 0 : 120);
}

/* Wait for the child at most `seconds` (0 = no limit); 1 when it was killed
 * for time. */
static int wait_child(pid_t pid, int alive, double seconds, int *status)
{
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int killed = 0;
    for (;;) {
        int ms = -1;
        if (seconds > 0) {
            clock_gettime(CLOCK_MONOTONIC, &t);
            double left = seconds - ((double)(t.tv_sec - t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - t0.tv_nsec));
            if (left <= 0) {
                kill(pid, SIGKILL);
                killed = 1;
                break;
            }
            ms = left > 1e6 ? 1000000000 : (int)(left * 1000) + 1;
        }
        struct pollfd p = {alive, POLLIN, 0};
        int r = poll(&p, 1, ms);
        if (r > 0)
            break; /* the pipe's end: the child exited (or closed it) */
        if (r < 0 && errno != EINTR)
            break;
    }
    while (waitpid(pid, status, 0) < 0 && errno == EINTR) {
    }
    return killed;
}

static tt_status get_text(tt_context *ctx, int fd, char **out)
{
    uint32_t n;
    tt_status st = tt_fd_read_(ctx, fd, &n, sizeof n);
    if (st)
        return st;
    if (n > (1u << 24))
        return tt_error(ctx, TT_ERR_INTERNAL, "reader child: corrupt message");
    char *s = tt_alloc(ctx, (size_t)n + 1);
    if (!s)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    if ((st = tt_fd_read_(ctx, fd, s, n))) {
        tt_free(ctx, s);
        return st;
    }
    s[n] = 0;
    *out = s;
    return TT_OK;
}

/* The child's trailer: its warnings replayed here, its status returned
 * (*limit_hit: it ran out of memory under the limit). */
static tt_status trailer(tt_context *ctx, int fd, uint64_t at, tt_status *child_status)
{
    int32_t s32;
    uint32_t nw;
    char *msg = NULL;
    tt_status st;
    if (lseek(fd, (off_t)at, SEEK_SET) != (off_t)at)
        return tt_error(ctx, TT_ERR_INTERNAL, "reader child: corrupt result");
    if ((st = tt_fd_read_(ctx, fd, &s32, sizeof s32)) || (st = get_text(ctx, fd, &msg)))
        return st;
    if ((st = tt_fd_read_(ctx, fd, &nw, sizeof nw))) {
        tt_free(ctx, msg);
        return st;
    }
    for (uint32_t i = 0; i < nw && !st; ++i) {
        char *w = NULL;
        if (!(st = get_text(ctx, fd, &w)))
            tt_warn(ctx, "%s", w);
        tt_free(ctx, w);
    }
    *child_status = (tt_status)s32;
    if (!st && s32 != TT_OK)
        tt_error(ctx, (tt_status)s32, "%s", msg);
    tt_free(ctx, msg);
    return st;
}

tt_status tt_isolated_(tt_context *ctx, const char *path, const char *reader, const char *format,
                       tt_isolated_fn_ run, tt_isolated_fn_ load, void *arg)
{
    int fd = memory_file(), alive[2] = {-1, -1};
    if (fd < 0 || pipe(alive) != 0) {
        if (fd >= 0)
            close(fd);
        return tt_error(ctx, TT_ERR_IO, "%s: cannot start the %s reader's process (%s)", path,
                        reader, strerror(errno));
    }
    const uint64_t limit = memory_limit();
    fflush(NULL); /* nothing buffered twice */
    pid_t pid = fork();
    if (pid == 0) {
        close(alive[0]);
        child_main(ctx, fd, alive[1], run, arg, limit);
    }
    close(alive[1]);
    if (pid < 0) {
        close(alive[0]);
        close(fd);
        return tt_error(ctx, TT_ERR_IO, "%s: cannot start the %s reader's process (%s)", path,
                        reader, strerror(errno));
    }
    int status = 0;
    int timed_out = wait_child(pid, alive[0], isolation.seconds, &status);
    close(alive[0]);
    unsigned char h[HEADER];
    uint64_t at = 0;
    int done = WIFEXITED(status) && WEXITSTATUS(status) == 0 && pread(fd, h, HEADER, 0) == HEADER &&
               memcmp(h, MAGIC, 8) == 0;
    if (done)
        memcpy(&at, h + 8, 8);
    tt_status st, child = TT_OK;
    const char *damaged = "the file is damaged or not a supported";
    if (timed_out)
        st = tt_error(ctx, TT_ERR_PARSE, "%s: the %s reader did not finish within %g s on this "
                      "file (it hangs); %s %s file", path, reader, isolation.seconds, damaged,
                      format);
    else if (WIFSIGNALED(status))
        st = tt_error(ctx, TT_ERR_PARSE, "%s: the %s reader crashed on this file (signal %d); %s "
                      "%s file", path, reader, WTERMSIG(status), damaged, format);
    else if (!done)
        st = tt_error(ctx, TT_ERR_PARSE, "%s: the %s reader stopped on this file (exit status "
                      "%d); %s %s file", path, reader, WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                      damaged, format);
    else if ((st = trailer(ctx, fd, at, &child)) == TT_OK && child == TT_OK) {
        st = lseek(fd, HEADER, SEEK_SET) == HEADER ? load(ctx, arg, fd)
                                                   : tt_error(ctx, TT_ERR_INTERNAL, "lseek");
    } else if (!st && child == TT_ERR_NOMEM && limit) {
        st = tt_error(ctx, TT_ERR_PARSE, "%s: the %s reader ran out of its memory limit (%.1f GB) "
                      "on this file; %s %s file (or too large for this machine)", path, reader,
                      (double)limit / 1e9, damaged, format);
    } else if (!st) {
        st = child; /* the reader's own error, message set by trailer() */
    }
    close(fd);
    return st;
}
