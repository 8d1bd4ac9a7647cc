/* Shared helpers of the fuzz targets (libFuzzer entry points, also linked
 * into the replay driver of the normal build).  Targets that need files
 * write the input into one private temporary directory per process. */
#ifndef TT_FUZZ_UTIL_H
#define TT_FUZZ_UTIL_H

#define _XOPEN_SOURCE 700
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A fuzz finding: print why and abort (libFuzzer saves the input). */
#define FUZZ_ASSERT(cond, ...)                                                   \
    do {                                                                         \
        if (!(cond)) {                                                           \
            fprintf(stderr, "%s:%d: FUZZ_ASSERT(%s): ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                        \
            fputc('\n', stderr);                                                 \
            abort();                                                             \
        }                                                                        \
    } while (0)

/* This process's scratch directory (created on first use, removed at exit). */
static char fuzz_dir_[256];
static inline void fuzz_dir_cleanup_(void)
{
    char cmd[300];
    if (fuzz_dir_[0]) {
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", fuzz_dir_);
        if (system(cmd)) {
        }
    }
}
static inline const char *fuzz_dir(void)
{
    if (!fuzz_dir_[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(fuzz_dir_, sizeof fuzz_dir_, "%s/tt-fuzz-XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(fuzz_dir_))
            abort();
        atexit(fuzz_dir_cleanup_);
    }
    return fuzz_dir_;
}

/* Write bytes to <fuzz_dir>/<name>; returns the path (static buffer per slot 0..3). */
static inline const char *fuzz_write(const char *name, const uint8_t *data, size_t size, int slot)
{
    static char path[4][512];
    snprintf(path[slot & 3], sizeof path[0], "%s/%s", fuzz_dir(), name);
    FILE *f = fopen(path[slot & 3], "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size))
        abort();
    fclose(f);
    return path[slot & 3];
}

#endif
