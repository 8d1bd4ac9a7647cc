/* bench_read: reading CT and generating the phantom.
 *   bench_read [SHARED_DATA_DIR]   (default ../shared/data beside the source)
 * Prints wall times (median of 3 for reads), voxel counts and peak RSS; each
 * read in process and isolated (the reader in a child process, as the
 * command line reads: tt_isolation_set), CPU of parent and child. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/extraction.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* this process and its waited-for children (the isolated reader) */
static double cpu(void)
{
    struct rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    getrusage(RUSAGE_CHILDREN, &b);
    return (double)(a.ru_utime.tv_sec + a.ru_stime.tv_sec + b.ru_utime.tv_sec + b.ru_stime.tv_sec) +
           1e-6 * (double)(a.ru_utime.tv_usec + a.ru_stime.tv_usec + b.ru_utime.tv_usec +
                           b.ru_stime.tv_usec);
}

static double cpu_children(void)
{
    struct rusage b;
    getrusage(RUSAGE_CHILDREN, &b);
    return (double)(b.ru_utime.tv_sec + b.ru_stime.tv_sec) +
           1e-6 * (double)(b.ru_utime.tv_usec + b.ru_stime.tv_usec);
}

static void isolate(int on)
{
    tt_isolation iso = {on, 900.0, 0};
    tt_isolation_set(&iso);
}

static long peak_rss_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void bench_mode(tt_context *ctx, const char *label, const char *path)
{
    struct stat sb;
    if (stat(path, &sb) != 0) {
        printf("%-22s skipped (%s absent)\n", label, path);
        return;
    }
    double t[3], c[3];
    tt_volume v;
    tt_volume_init(&v);
    for (int r = 0; r < 3; ++r) {
        double t0 = now(), c0 = cpu();
        if (tt_volume_read(ctx, path, NULL, &v) != TT_OK) {
            printf("%-22s failed: %s\n", label, tt_context_message(ctx));
            return;
        }
        t[r] = now() - t0;
        c[r] = cpu() - c0;
    }
    qsort(t, 3, sizeof t[0], cmp_d);
    qsort(c, 3, sizeof c[0], cmp_d);
    printf("%-22s %8.3f s wall %8.3f s cpu  %zu x %zu x %zu%s\n", label, t[1], c[1], v.dim[0],
           v.dim[1], v.dim[2],
           v.meta && v.meta->resampled ? " (resampled)" : "");
    tt_volume_free(&v);
}

static void bench_one(tt_context *ctx, const char *label, const char *path)
{
    char l[64];
    isolate(0);
    snprintf(l, sizeof l, "%s", label);
    bench_mode(ctx, l, path);
    isolate(1);
    snprintf(l, sizeof l, "%s isolated", label);
    bench_mode(ctx, l, path);
    isolate(0);
}

int main(int argc, char **argv)
{
    char base[4096];
    snprintf(base, sizeof base, "%s", argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT);
    tt_context *ctx = tt_context_create(NULL);
    char p[4200];
    snprintf(p, sizeof p, "%s/chest-cta/dicom", base);
    bench_one(ctx, "chest-cta DICOM", p);
    snprintf(p, sizeof p, "%s/chest-cta/ct.nii.gz", base);
    bench_one(ctx, "chest-cta NIfTI", p);
    snprintf(p, sizeof p, "%s/ct-gantry-tilt", base);
    bench_one(ctx, "gantry tilt DICOM", p);
    snprintf(p, sizeof p, "%s/ct-jpeg2000", base);
    bench_one(ctx, "JPEG 2000 DICOM", p);

    tt_phantom_options o;
    tt_phantom_options_default(&o);
    o.dim[0] = o.dim[1] = 512;
    o.dim[2] = 300;
    o.spacing[0] = o.spacing[1] = 0.7;
    o.spacing[2] = 0.8;
    tt_tree *tree = NULL;
    tt_volume v;
    tt_volume_init(&v);
    double t0 = now(), c0 = cpu();
    if (tt_phantom_tree(ctx, &o, &tree) != TT_OK) {
        printf("phantom tree failed: %s\n", tt_context_message(ctx));
        return 1;
    }
    double t1 = now();
    if (tt_phantom_volume(ctx, &o, tree, &v) != TT_OK) {
        printf("phantom volume failed: %s\n", tt_context_message(ctx));
        return 1;
    }
    double t2 = now(), c2 = cpu();
    printf("phantom 512x512x300     tree %.3f s (%zu segments, %zu sections), volume %.3f s wall "
           "(tree+volume %.3f s cpu), peak RSS %ld MB\n",
           t1 - t0, tt_tree_segment_count(tree), tt_tree_section_count(tree), t2 - t1, c2 - c0,
           peak_rss_mb());
    char dir[] = "/tmp/bench_read_XXXXXX";
    if (mkdtemp(dir)) {
        char sub[64];
        snprintf(sub, sizeof sub, "%s/dicom", dir);
        tt_dicom_write_options w;
        tt_dicom_write_options_default(&w);
        w.reproducible = 1;
        double t3 = now();
        tt_status st = tt_volume_write_dicom(ctx, &v, sub, &w, NULL);
        double t4 = now();
        if (st == TT_OK) {
            printf("phantom DICOM write     %.3f s (300 files)\n", t4 - t3);
            for (int iso = 0; iso < 2; ++iso) {
                tt_volume r;
                tt_volume_init(&r);
                isolate(iso);
                double t5 = now(), c5 = cpu(), k5 = cpu_children();
                st = tt_volume_read(ctx, sub, NULL, &r);
                printf("phantom DICOM read%s %.3f s wall %.3f s cpu (child %.3f s)%s, peak RSS "
                       "%ld MB\n", iso ? " isolated" : "         ", now() - t5, cpu() - c5,
                       cpu_children() - k5, st ? " FAILED" : "", peak_rss_mb());
                tt_volume_free(&r);
            }
            isolate(0);
            for (int k = 1; k <= 300; ++k) {
                snprintf(p, sizeof p, "%s/IM%04d.dcm", sub, k);
                remove(p);
            }
        } else {
            printf("phantom DICOM write failed: %s\n", tt_context_message(ctx));
        }
        remove(sub);
        remove(dir);
    }
    tt_volume_free(&v);
    tt_tree_destroy(tree);
    tt_context_destroy(ctx);
    return 0;
}
