/* Temporaries of dead runs (mesher.h, tt_remove_stale_temps): the atomic
 * outputs write "<name>.tmp-<pid>-..." beside their target; a run killed by
 * a signal or for memory cannot remove its own, so the next run that writes
 * the same target removes every such entry whose process no longer exists. */
#define _XOPEN_SOURCE 700
#include "tubetree/mesher.h"

#include <dirent.h>
#include <errno.h>
#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

/* The pid after `prefix` in name, then '-' and the rest in *rest; 0 if none. */
static long owner(const char *name, const char *prefix, const char **rest)
{
    size_t n = strlen(prefix);
    if (strncmp(name, prefix, n) != 0)
        return 0;
    const char *p = name + n;
    long pid = 0;
    while (*p >= '0' && *p <= '9' && pid < 100000000)
        pid = pid * 10 + (*p++ - '0');
    if (p == name + n || *p != '-')
        return 0;
    *rest = p + 1;
    return pid;
}

static int dead(long pid)
{
    return pid > 0 && pid != (long)getpid() && kill((pid_t)pid, 0) != 0 && errno == ESRCH;
}

/* mkdtemp's six characters */
static int six(const char *s)
{
    size_t n = strlen(s);
    return n == 6 && strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789") == 6;
}

/* tt_temp_path's "<n><ext>" */
static int attempt_ext(const char *s, const char *ext)
{
    size_t n = strspn(s, "0123456789");
    return n > 0 && strcmp(s + n, ext) == 0;
}

size_t tt_remove_stale_temps(const char *path)
{
    char dir[4096], base[1024], stem[1024], pre[4][1100];
    size_t len = strlen(path);
    while (len > 1 && path[len - 1] == '/')
        --len;
    const char *slash = NULL;
    for (size_t i = 0; i < len; ++i)
        if (path[i] == '/')
            slash = path + i;
    size_t b0 = slash ? (size_t)(slash - path) + 1 : 0;
    if (len - b0 == 0 || len - b0 >= sizeof base || b0 >= sizeof dir)
        return 0;
    snprintf(dir, sizeof dir, "%.*s", b0 ? (int)b0 : 1, b0 ? path : ".");
    snprintf(base, sizeof base, "%.*s", (int)(len - b0), path + b0);
    const char *dot = strrchr(base, '.');
    const char *ext = dot && dot != base ? dot : base + strlen(base);
    snprintf(stem, sizeof stem, "%.*s", (int)(ext - base), base);
    snprintf(pre[0], sizeof pre[0], "%s.tmp-", base);  /* directories (mkdtemp) */
    snprintf(pre[1], sizeof pre[1], ".%s.tmp-", base); /* hidden directories */
    snprintf(pre[2], sizeof pre[2], "%s.old-", base);  /* an old output moved aside */
    snprintf(pre[3], sizeof pre[3], "%s.tmp-", stem);  /* files: tt_temp_path */
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    size_t removed = 0;
    char target[4096], entry[8192];
    snprintf(target, sizeof target, "%.*s", (int)len, path);
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        const char *rest = NULL;
        int kind = -1;
        long pid = 0;
        for (int k = 0; k < 4 && kind < 0; ++k) {
            pid = owner(e->d_name, pre[k], &rest);
            if (pid && (k < 3 ? six(rest) : attempt_ext(rest, ext)))
                kind = k;
        }
        if (kind < 0 || !dead(pid))
            continue;
        snprintf(entry, sizeof entry, "%s%s%s", dir, dir[strlen(dir) - 1] == '/' ? "" : "/",
                 e->d_name);
        struct stat sb;
        if (lstat(entry, &sb) != 0 || (kind < 3) != (S_ISDIR(sb.st_mode) != 0))
            continue;
        if (kind == 2 && access(target, F_OK) != 0 && rename(entry, target) == 0) {
            ++removed; /* killed between moving the old output aside and the new one in */
            continue;
        }
        if (kind < 3 ? nftw(entry, rm_entry, 16, FTW_DEPTH | FTW_PHYS) == 0 : remove(entry) == 0)
            ++removed;
    }
    closedir(d);
    return removed;
}
