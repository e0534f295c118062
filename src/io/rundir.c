/* rundir.c: what an output folder holds of a run, and readying one for a
 * new run, so that a run never writes over another one's files unasked and
 * --overwrite never leaves an old run's files mixed with the new ones.
 *
 * A folder holds a run when it holds any of the files a run writes (below).
 * Other files are the user's: they neither make a folder a run's nor are
 * ever removed.
 */
#include "rundir.h"
#include "bed/run.h"
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Every file a run writes at the top of its folder (output.c, snapshot.c,
 * run.c), finished results first. A new output must be added here. Each
 * may also be left as NAME.tmp (tg_write_atomic, checkpoint.c). */
static const char *const run_files[] = {
    "summary.txt", "clusters.csv", "checkpoint.bin", "timeseries.csv", "snapshots.pvd", "vessel.vtp",
    "case.ini",
};
#define NFILES (sizeof run_files / sizeof run_files[0])
#define SNAP_DIR "snapshots" /* snap_NNNNN.vtp (and .tmp), snapshot.c */

/* snap_NNNNN.vtp or snap_NNNNN.vtp.tmp */
static int is_snapshot(const char *name)
{
    if (strncmp(name, "snap_", 5))
        return 0;
    const char *p = name + 5;
    if (*p < '0' || *p > '9')
        return 0;
    while (*p >= '0' && *p <= '9')
        p++;
    return !strcmp(p, ".vtp") || !strcmp(p, ".vtp.tmp");
}

static void add_name(tg_rundir *r, const char *name)
{
    size_t n = strlen(r->files);
    snprintf(r->files + n, sizeof r->files - n, "%s%s", n ? ", " : "", name);
}

static int present(const char *dir, const char *name)
{
    char path[2048];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return lstat(path, &st) == 0;
}

/* The snapshots in dir/snapshots, -1 if it is not a folder. */
static int count_snapshots(const char *dir)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/" SNAP_DIR, dir);
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += is_snapshot(e->d_name);
    closedir(d);
    return n;
}

/* summary.txt's "name NAME" line */
static void read_name(const char *dir, char *name, size_t n)
{
    char path[2048], line[512];
    snprintf(path, sizeof path, "%s/summary.txt", dir);
    FILE *f = fopen(path, "r");
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "name ", 5)) {
            line[strcspn(line, "\n")] = '\0';
            snprintf(name, n, "%s", line + 5);
            break;
        }
    if (f)
        fclose(f);
}

tg_status tg_rundir_inspect(const char *dir, tg_rundir *r, tg_error *err)
{
    memset(r, 0, sizeof *r);
    /* room for the longest name a run puts after it (run.h, outdir) */
    size_t max = sizeof ((tg_run *)0)->outdir - 1;
    if (strlen(dir) > max)
        return tg_error_set(err, TG_EINPUT, "output folder name longer than %zu characters: %.40s...", max, dir);
    struct stat st;
    if (stat(dir, &st) != 0) {
        if (errno == ENOENT || errno == ENOTDIR)
            return TG_OK; /* to be created, or said why not */
        return tg_error_set(err, TG_EINPUT, "cannot use %s as the output folder: %s", dir, strerror(errno));
    }
    if (!S_ISDIR(st.st_mode))
        return tg_error_set(err, TG_EINPUT, "cannot use %s as the output folder: it exists and is not a folder", dir);
    r->exists = 1;
    int any = 0;
    for (size_t k = 0; k < NFILES; k++) {
        char tmp[64];
        snprintf(tmp, sizeof tmp, "%s.tmp", run_files[k]);
        if (present(dir, run_files[k])) {
            add_name(r, run_files[k]);
            any = 1;
        }
        if (present(dir, tmp)) {
            add_name(r, tmp);
            any = 1;
        }
    }
    int ns = count_snapshots(dir);
    if (ns >= 0) {
        char what[64];
        snprintf(what, sizeof what, SNAP_DIR "/ with %d snapshot%s", ns, ns == 1 ? "" : "s");
        add_name(r, what);
        any = 1;
    }
    /* clusters.csv is written last (docs/restart.md) */
    if (present(dir, "summary.txt") && present(dir, "clusters.csv")) {
        r->state = TG_RUNDIR_FINISHED;
        read_name(dir, r->name, sizeof r->name);
    } else if (present(dir, "checkpoint.bin")) {
        r->state = TG_RUNDIR_RESUMABLE;
    } else {
        r->state = any ? TG_RUNDIR_STARTED : TG_RUNDIR_FREE;
    }
    return TG_OK;
}

static tg_status remove_file(const char *path, tg_error *err)
{
    if (unlink(path) != 0 && errno != ENOENT)
        return tg_error_set(err, TG_EIO, "cannot remove %s: %s", path, strerror(errno));
    return TG_OK;
}

/* The run's files, results first, so that a folder left half cleared is
 * never taken for a finished run. */
static tg_status clear(const char *dir, tg_error *err)
{
    char path[2048];
    tg_status st = TG_OK;
    for (size_t k = 0; k < NFILES && st == TG_OK; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, run_files[k]);
        st = remove_file(path, err);
        snprintf(path, sizeof path, "%s/%s.tmp", dir, run_files[k]);
        if (st == TG_OK)
            st = remove_file(path, err);
    }
    snprintf(path, sizeof path, "%s/" SNAP_DIR, dir);
    DIR *d = st == TG_OK ? opendir(path) : NULL;
    struct dirent *e;
    while (d && st == TG_OK && (e = readdir(d))) {
        char sub[2400];
        snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
        if (is_snapshot(e->d_name))
            st = remove_file(sub, err);
    }
    if (d) {
        closedir(d);
        /* a folder the user also keeps files in stays */
        if (st == TG_OK && rmdir(path) != 0 && errno != ENOTEMPTY && errno != EEXIST)
            st = tg_error_set(err, TG_EIO, "cannot remove %s: %s", path, strerror(errno));
    }
    return st;
}

tg_status tg_rundir_prepare(const char *dir, int overwrite, tg_error *err)
{
    tg_rundir r;
    tg_status st = tg_rundir_inspect(dir, &r, err);
    if (st != TG_OK)
        return st;
    if (r.state != TG_RUNDIR_FREE && !overwrite) {
        char of[200] = "", resume[1200] = "";
        if (r.name[0])
            snprintf(of, sizeof of, " of %s", r.name);
        if (r.state == TG_RUNDIR_RESUMABLE)
            snprintf(resume, sizeof resume, "carry it on with `tangle resume %s`, ", dir);
        const char *what = r.state == TG_RUNDIR_FINISHED    ? "a finished run"
                           : r.state == TG_RUNDIR_RESUMABLE ? "an unfinished run with a checkpoint"
                                                            : "an unfinished run without a checkpoint, which cannot be resumed";
        return tg_error_set(err, TG_EINPUT, "%s holds %s%s (%s); %schoose another -o, or pass --overwrite to replace it",
                            dir, what, of, r.files, resume);
    }
    if (r.exists && access(dir, W_OK | X_OK) != 0)
        return tg_error_set(err, TG_EINPUT, "cannot write in the output folder %s: %s", dir, strerror(errno));
    if (r.state != TG_RUNDIR_FREE && (st = clear(dir, err)) != TG_OK)
        return st;
    if (!r.exists && tg_mkdir_p(dir) != 0)
        return tg_error_set(err, TG_EINPUT, "cannot create the output folder %s: %s", dir, strerror(errno));
    return TG_OK;
}
