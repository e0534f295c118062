/* spawn_util.h: helpers for the tests that drive the tangle program as a
 * user would (test_restart, test_badinput): start it with posix_spawn, send
 * it signals, read and compare the files it leaves. Everything is static
 * inline so that a test that uses only part of it still builds with
 * -Wall -Wextra -Werror. */
#ifndef TG_SPAWN_UTIL_H
#define TG_SPAWN_UTIL_H
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

/* The tangle program: $TG_BINARY_DIR/tangle (CMake sets it for tests). */
static inline const char *tg_tangle_bin(void)
{
    static char buf[4096];
    const char *d = getenv("TG_BINARY_DIR");
    snprintf(buf, sizeof buf, "%s/tangle", d && d[0] ? d : ".");
    return buf;
}

static inline int tg_sanitized(void)
{
    const char *s = getenv("TG_SANITIZED");
    return s && s[0] && strcmp(s, "0");
}

/* An argument vector that owns its strings. */
typedef struct {
    char *v[128];
    int n;
} tg_args;

static inline void tg_args_add(tg_args *a, const char *s)
{
    if (a->n < 126) {
        a->v[a->n++] = strdup(s);
        a->v[a->n] = NULL;
    }
}

static inline void tg_args_free(tg_args *a)
{
    for (int k = 0; k < a->n; k++)
        free(a->v[k]);
    a->n = 0;
    a->v[0] = NULL;
}

/* Starts a->v[0] with stdout and stderr sent to files (NULL: /dev/null).
 * Returns the pid, or -1. */
static inline pid_t tg_spawn(const tg_args *a, const char *out_path, const char *err_path)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path ? out_path : "/dev/null",
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path ? err_path : "/dev/null",
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid;
    int rc = posix_spawn(&pid, a->v[0], &fa, NULL, a->v, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc) {
        fprintf(stderr, "posix_spawn %s: %s\n", a->v[0], strerror(rc));
        return -1;
    }
    return pid;
}

/* waitpid's status, or -1. */
static inline int tg_wait(pid_t pid)
{
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return -1;
    return st;
}

/* Runs to the end; returns the exit status (0..255), 128 + signal if it was
 * killed, or -1 if it could not be started. */
static inline int tg_run_cmd(const tg_args *a, const char *out_path, const char *err_path)
{
    pid_t pid = tg_spawn(a, out_path, err_path);
    if (pid < 0)
        return -1;
    int st = tg_wait(pid);
    if (st < 0)
        return -1;
    if (WIFEXITED(st))
        return WEXITSTATUS(st);
    if (WIFSIGNALED(st))
        return 128 + WTERMSIG(st);
    return -1;
}

static inline double tg_wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline void tg_sleep(double s)
{
    if (s <= 0)
        return;
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) < 0 && errno == EINTR) {
    }
}

/* Whole file, NUL-terminated (the NUL not counted in *len); NULL if absent. */
static inline char *tg_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0, got;
    char *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 == cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                buf = NULL;
            } else {
                buf = nb;
            }
        }
    }
    fclose(f);
    if (buf)
        buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

static inline int tg_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int bad = fwrite(data, 1, len, f) != len;
    if (fclose(f) != 0)
        bad = 1;
    return bad ? -1 : 0;
}

static inline int tg_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* 1 if the file holds needle (case-sensitive). */
static inline int tg_file_contains(const char *path, const char *needle)
{
    char *s = tg_read_file(path, NULL);
    int yes = s && strstr(s, needle);
    free(s);
    return yes;
}

/* Prints a file to stdout with a prefix on each line (for the test log). */
static inline void tg_print_file(const char *prefix, const char *path)
{
    char *s = tg_read_file(path, NULL);
    if (!s)
        return;
    for (char *p = s; *p;) {
        char *e = strchr(p, '\n');
        printf("%s%.*s\n", prefix, e ? (int)(e - p) : (int)strlen(p), p);
        if (!e)
            break;
        p = e + 1;
    }
    free(s);
}

/* Removes a file or a folder tree. */
static inline int tg_rm_rf(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? 0 : -1;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        if (!d)
            return -1;
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            char sub[4096];
            snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
            tg_rm_rf(sub);
        }
        closedir(d);
        return rmdir(path);
    }
    return unlink(path);
}

/* Copies the plain files of a folder (not recursive) into a new folder. */
static inline int tg_copy_dir(const char *src, const char *dst)
{
    if (mkdir(dst, 0777) != 0 && errno != EEXIST)
        return -1;
    DIR *d = opendir(src);
    if (!d)
        return -1;
    struct dirent *e;
    int bad = 0;
    while ((e = readdir(d))) {
        char a[4096], b[4096];
        snprintf(a, sizeof a, "%s/%s", src, e->d_name);
        snprintf(b, sizeof b, "%s/%s", dst, e->d_name);
        struct stat st;
        if (stat(a, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        size_t n;
        char *s = tg_read_file(a, &n);
        if (!s || tg_write_file(b, s, n))
            bad = 1;
        free(s);
    }
    closedir(d);
    return bad ? -1 : 0;
}

static inline uint64_t tg_fnv1a(const void *p, size_t n)
{
    const unsigned char *c = p;
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= c[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

/* What a folder holds, to tell whether anything in it changed: every entry
 * (recursively) with its type, size, modification time (ns) and content
 * hash. */
typedef struct {
    char name[256];
    int dir;
    long long size, mtime_ns;
    uint64_t hash;
} tg_entry;

typedef struct {
    int exists;
    int n;
    tg_entry e[256];
} tg_dirstate;

static inline void tg_dirstate_walk(tg_dirstate *s, const char *root, const char *rel)
{
    char path[4096];
    snprintf(path, sizeof path, "%s%s%s", root, rel[0] ? "/" : "", rel);
    DIR *d = opendir(path);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || s->n == 256)
            continue;
        tg_entry *t = &s->e[s->n++];
        memset(t, 0, sizeof *t);
        snprintf(t->name, sizeof t->name, "%s%s%s", rel, rel[0] ? "/" : "", e->d_name);
        char full[4096];
        snprintf(full, sizeof full, "%s/%s", root, t->name);
        struct stat st;
        if (lstat(full, &st) != 0)
            continue;
        t->dir = S_ISDIR(st.st_mode);
        t->size = (long long)st.st_size;
        t->mtime_ns = (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
        if (t->dir) {
            char sub[256];
            snprintf(sub, sizeof sub, "%s", t->name);
            tg_dirstate_walk(s, root, sub);
        } else {
            size_t n;
            char *c = tg_read_file(full, &n);
            t->hash = c ? tg_fnv1a(c, n) : 0;
            free(c);
        }
    }
    closedir(d);
}

static inline int tg_entry_cmp(const void *a, const void *b)
{
    return strcmp(((const tg_entry *)a)->name, ((const tg_entry *)b)->name);
}

static inline void tg_dirstate_take(tg_dirstate *s, const char *dir)
{
    memset(s, 0, sizeof *s);
    struct stat st;
    s->exists = stat(dir, &st) == 0;
    if (s->exists)
        tg_dirstate_walk(s, dir, "");
    qsort(s->e, (size_t)s->n, sizeof s->e[0], tg_entry_cmp);
}

/* 1 if equal; otherwise prints the first difference. */
static inline int tg_dirstate_same(const tg_dirstate *a, const tg_dirstate *b)
{
    if (a->exists != b->exists) {
        printf("     folder %s\n", a->exists ? "was removed" : "was created");
        return 0;
    }
    if (a->n != b->n) {
        printf("     %d entries before, %d after\n", a->n, b->n);
        for (int k = 0; k < b->n; k++)
            printf("       after: %s\n", b->e[k].name);
        return 0;
    }
    for (int k = 0; k < a->n; k++) {
        const tg_entry *x = &a->e[k], *y = &b->e[k];
        if (strcmp(x->name, y->name) || x->dir != y->dir || x->size != y->size ||
            x->mtime_ns != y->mtime_ns || x->hash != y->hash) {
            printf("     %s changed (size %lld -> %lld, mtime %lld -> %lld ns)\n", x->name,
                   x->size, y->size, x->mtime_ns, y->mtime_ns);
            return 0;
        }
    }
    return 1;
}

/* A fresh temporary folder for a test: $TMPDIR/NAME_XXXXXX. */
static inline int tg_make_tmpdir(const char *name, char *out, size_t n)
{
    const char *t = getenv("TMPDIR");
    snprintf(out, n, "%s/%s_XXXXXX", t && t[0] ? t : "/tmp", name);
    return mkdtemp(out) ? 0 : -1;
}
/* The tests' own small bed (the old quick case, scaled to a 0.4 m vessel):
 * 100 u(2:6,90) clusters fill in three batches, settle for 0.2 s and
 * discharge through a 0.36 m outlet, in 1.6 s of simulated time. A copy,
 * so that edits of cases/quick.ini do not change what the tests test. */
static inline const char *tg_test_case_text(void)
{
    return "; written by a tangle test (tests/spawn_util.h)\n"
           "[run]\nname = testbed\nseed = 1\nend_time = 1.6\noutput_interval = 0.02\n"
           "snapshot_interval = 0\ncheckpoint_interval = 0.05\nthreads = 1\n"
           "[time]\ndt = 5e-5\n"
           "[material]\nyoungs_modulus = 1e7\npoisson_ratio = 0.35\nrestitution = 0.97\n"
           "friction = 0.3\ndensity = 1760\n"
           "[wall]\nyoungs_modulus = 1e7\npoisson_ratio = 0.35\nrestitution = 0.97\nfriction = 0.3\n"
           "[vessel]\ndiameter = 0.4\nheight = 1.2\ncone_angle = 30\noutlet_diameter = 0.36\n"
           "remove_depth = 0.5\n"
           "[particles]\nshapes = u(2:6,90)\nradius = 0.015\ncount = 100\n"
           "[fill]\nmode = follow\ndrop_height = 0.1\nregion_height = 0.4\ninterval = 0.35\n"
           "batch = 0\ninsert_speed = 0\nmax_attempts = 200\n"
           "[settle]\nrest_speed = 0.02\nhold_time = 0.1\nmax_time = 0.2\n"
           "[discharge]\narch_time = 2\nlayers = 8\n"
           "[health]\nmax_overlap = 0.9\nmax_speed = 100\n";
}

/* Writes it to DIR/testbed.ini; path gets the file's name. */
static inline int tg_write_test_case(const char *dir, char *path, size_t n)
{
    snprintf(path, n, "%s/testbed.ini", dir);
    return tg_write_file(path, tg_test_case_text(), strlen(tg_test_case_text()));
}
/* summary.txt files equal line by line, but for their wall-clock lines
 * (wall_time_s, sphere_steps_per_s); prints the first line that differs. */
static inline int tg_is_wall_line(const char *l)
{
    return !strncmp(l, "wall_time_s ", 12) || !strncmp(l, "sphere_steps_per_s ", 19);
}

static inline int tg_summary_equal(const char *a, const char *b)
{
    for (;;) {
        while (*a && tg_is_wall_line(a)) a = strchr(a, '\n') ? strchr(a, '\n') + 1 : a + strlen(a);
        while (*b && tg_is_wall_line(b)) b = strchr(b, '\n') ? strchr(b, '\n') + 1 : b + strlen(b);
        if (!*a || !*b)
            return !*a && !*b;
        const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
        size_t la = ea ? (size_t)(ea - a) + 1 : strlen(a), lb = eb ? (size_t)(eb - b) + 1 : strlen(b);
        if (la != lb || memcmp(a, b, la)) {
            printf("     differs: '%.*s' vs '%.*s'\n", (int)la - 1, a, (int)lb - 1, b);
            return 0;
        }
        a += la;
        b += lb;
    }
}

/* tangle run CASE -o OUT --set S... (the sets may be NULL when n is 0) */
static inline void tg_args_run(tg_args *a, const char *case_path, const char *out, int n,
                               const char *const *sets)
{
    tg_args_add(a, tg_tangle_bin());
    tg_args_add(a, "run");
    tg_args_add(a, case_path);
    tg_args_add(a, "-o");
    tg_args_add(a, out);
    for (int k = 0; k < n; k++) {
        tg_args_add(a, "--set");
        tg_args_add(a, sets[k]);
    }
}

/* The end of a test that worked in dir: removes it when rc (check_done's
 * status) is 0, else keeps it and says where; returns rc. */
static inline int tg_leave_workdir(const char *dir, int rc)
{
    if (rc == 0)
        tg_rm_rf(dir);
    else
        printf("kept %s for inspection\n", dir);
    return rc;
}

#endif
