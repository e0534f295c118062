/* The output folder (docs/restart.md, "The output folder"): `tangle run`
 * never writes over another run unasked, and --overwrite never leaves the
 * old run's files mixed with the new ones. Driven as a user would, on a tiny
 * case (5 clusters, 0.05 s, snapshots and checkpoints every 0.02 s):
 *
 * (1) A folder that holds a finished run, an unfinished one with a
 *     checkpoint, or one without a checkpoint is refused by `tangle run`
 *     (the same case and another one): exit status 2, a message that names
 *     the folder, what it holds and what to do (another -o, `tangle resume`
 *     where it can be resumed, --overwrite), and the folder exactly as it
 *     was (names, sizes, mtimes, content hashes).
 * (2) An empty folder, and one holding only files that are not a run's,
 *     are used as they are; those files are left alone.
 * (3) --overwrite removes the old run's files and only those: no stale
 *     checkpoint, collection or snapshot is left beside the new run's (when
 *     it writes none, and when it writes fewer), and the user's files, in
 *     the folder and in snapshots/, are kept. A bad case with --overwrite
 *     is refused before anything is removed.
 * (4) An -o that cannot be a folder (a file, a path through a file, a name
 *     too long) is refused with status 2 and nothing is created.
 * (5) `tangle resume` on a finished run says there is nothing to resume
 *     and writes nothing (status 0); on a checkpoint of another format
 *     version and with --threads abc it refuses with status 2, untouched.
 */
#include "check.h"
#include "spawn_util.h"
#include <stdarg.h>

/* base holds the stderr logs and the work folder w, where all else is */
static char base[2048], work[2100], case_path[2200], other_path[2200];

static const char *tiny_case =
    "; written by tests/test_rundir.c\n"
    "[run]\nname = tiny\nend_time = 0.05\noutput_interval = 0.01\nsnapshot_interval = 0.02\n"
    "checkpoint_interval = 0.02\nthreads = 1\n"
    "[vessel]\ndiameter = 0.4\nheight = 1.2\noutlet_diameter = 0.36\n"
    "[particles]\ncount = 5\n";

/* tangle ARGS... (NULL-terminated), stderr to base/last.stderr; the exit
 * status, and *msg the stderr text (to be freed) */
static int tangle(char **msg, ...)
{
    tg_args a = {0};
    tg_args_add(&a, tg_tangle_bin());
    va_list ap;
    va_start(ap, msg);
    for (const char *s; (s = va_arg(ap, const char *));)
        tg_args_add(&a, s);
    va_end(ap);
    char errp[4096];
    snprintf(errp, sizeof errp, "%s/last.stderr", base);
    int rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    *msg = tg_read_file(errp, NULL);
    if (!*msg)
        *msg = strdup("");
    return rc;
}

static void path_in(char *out, size_t n, const char *dir, const char *name)
{
    snprintf(out, n, "%s/%s", dir, name);
}

static void copy_file(const char *from_dir, const char *to_dir, const char *name)
{
    char a[4096], b[4096];
    size_t n;
    path_in(a, sizeof a, from_dir, name);
    path_in(b, sizeof b, to_dir, name);
    char *s = tg_read_file(a, &n);
    if (s)
        tg_write_file(b, s, n);
    free(s);
}

/* Checks rc == want, that msg holds each of the NULL-terminated texts, and
 * that dir is as it was (before). */
static void expect(const char *label, int rc, int want, const char *msg, const tg_dirstate *before,
                   const char *dir, ...)
{
    char what[1024];
    printf("     %s: %s", label, msg[0] ? msg : "(no stderr)\n");
    snprintf(what, sizeof what, "%s: exit status", label);
    CHECK_ABS(what, rc, want, 0);
    va_list ap;
    va_start(ap, dir);
    for (const char *s; (s = va_arg(ap, const char *));) {
        snprintf(what, sizeof what, "%s: message says '%s'", label, s);
        CHECK(what, strstr(msg, s) != NULL);
    }
    va_end(ap);
    if (before) {
        tg_dirstate after;
        tg_dirstate_take(&after, dir);
        snprintf(what, sizeof what, "%s: %s untouched", label, dir);
        CHECK(what, tg_dirstate_same(before, &after));
    }
}

static int count_snapshots(const char *dir)
{
    char p[4096];
    path_in(p, sizeof p, dir, "snapshots");
    DIR *d = opendir(p);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        n += !strncmp(e->d_name, "snap_", 5);
    if (d)
        closedir(d);
    return n;
}

/* (1) */
static void refusals(const char *fin)
{
    char dir[4096], p[4096], need[4200], *msg;
    tg_dirstate before;
    int rc;

    tg_dirstate_take(&before, fin);
    rc = tangle(&msg, "run", case_path, "-o", fin, NULL);
    snprintf(need, sizeof need, "tangle: %s holds a finished run of tiny (summary.txt, clusters.csv", fin);
    expect("finished run, same case", rc, 2, msg, &before, fin, need, "snapshots/ with 3 snapshots",
           "choose another -o, or pass --overwrite to replace it", NULL);
    free(msg);
    rc = tangle(&msg, "run", other_path, "-o", fin, NULL);
    expect("finished run, another case", rc, 2, msg, &before, fin, need, "--overwrite", NULL);
    free(msg);

    /* interrupted: the checkpoint without the results */
    path_in(dir, sizeof dir, work, "interrupted");
    tg_copy_dir(fin, dir);
    path_in(p, sizeof p, dir, "summary.txt");
    unlink(p);
    path_in(p, sizeof p, dir, "clusters.csv");
    unlink(p);
    tg_dirstate_take(&before, dir);
    rc = tangle(&msg, "run", case_path, "-o", dir, NULL);
    snprintf(need, sizeof need, "tangle: %s holds an unfinished run with a checkpoint (checkpoint.bin", dir);
    char resume[4200];
    snprintf(resume, sizeof resume, "carry it on with `tangle resume %s`, choose another -o, or pass --overwrite", dir);
    expect("interrupted run", rc, 2, msg, &before, dir, need, resume, NULL);
    free(msg);

    /* killed before its first checkpoint */
    path_in(dir, sizeof dir, work, "started");
    mkdir(dir, 0777);
    copy_file(fin, dir, "timeseries.csv");
    copy_file(fin, dir, "vessel.vtp");
    tg_dirstate_take(&before, dir);
    rc = tangle(&msg, "run", case_path, "-o", dir, NULL);
    snprintf(need, sizeof need, "tangle: %s holds an unfinished run without a checkpoint, which cannot be resumed "
             "(timeseries.csv, vessel.vtp); choose another -o, or pass --overwrite", dir);
    expect("run without a checkpoint", rc, 2, msg, &before, dir, need, NULL);
    free(msg);
}

/* (2) */
static void accepted(void)
{
    char dir[4096], p[4096], what[512], *msg;
    path_in(dir, sizeof dir, work, "empty");
    mkdir(dir, 0777);
    int rc = tangle(&msg, "run", case_path, "-o", dir, NULL);
    free(msg);
    path_in(p, sizeof p, dir, "summary.txt");
    CHECK_ABS("empty folder: accepted, exit status", rc, 0, 0);
    CHECK("empty folder: the run is written in it", tg_exists(p));

    path_in(dir, sizeof dir, work, "notes");
    mkdir(dir, 0777);
    path_in(p, sizeof p, dir, "notes.txt");
    tg_write_file(p, "my notes\n", 9);
    tg_dirstate before, after;
    tg_dirstate_take(&before, dir);
    tg_sleep(0.01);
    rc = tangle(&msg, "run", case_path, "-o", dir, NULL);
    free(msg);
    tg_dirstate_take(&after, dir);
    CHECK_ABS("folder of other files: accepted, exit status", rc, 0, 0);
    const tg_entry *e = NULL;
    for (int k = 0; k < after.n; k++)
        if (!strcmp(after.e[k].name, "notes.txt"))
            e = &after.e[k];
    snprintf(what, sizeof what, "folder of other files: notes.txt left alone");
    CHECK(what, e && before.n == 1 && e->mtime_ns == before.e[0].mtime_ns && e->hash == before.e[0].hash);
}

/* A copy of the finished run, its snapshots replaced by nstale stale ones,
 * with the user's notes.txt beside them (and snapshots/mine.txt if mine). */
static void stale_copy(const char *fin, const char *dir, int nstale, int mine)
{
    char p[4096];
    tg_copy_dir(fin, dir);
    path_in(p, sizeof p, dir, "snapshots");
    mkdir(p, 0777);
    for (int k = 0; k < nstale; k++) {
        char s[4200];
        snprintf(s, sizeof s, "%s/snapshots/snap_%05d.vtp", dir, k);
        tg_write_file(s, "stale\n", 6);
    }
    if (mine) {
        path_in(p, sizeof p, dir, "snapshots/mine.txt");
        tg_write_file(p, "mine\n", 5);
    }
    path_in(p, sizeof p, dir, "notes.txt");
    tg_write_file(p, "my notes\n", 9);
}

/* (3) */
static void overwrite(const char *fin)
{
    char dir[4096], p[4096], what[512], *msg;
    tg_dirstate before;

    /* a bad case: refused before anything is removed */
    path_in(dir, sizeof dir, work, "ow-bad");
    stale_copy(fin, dir, 6, 1);
    tg_dirstate_take(&before, dir);
    int rc = tangle(&msg, "run", case_path, "-o", dir, "--overwrite", "--set", "particles.count=0", NULL);
    expect("--overwrite, bad case", rc, 2, msg, &before, dir, "--set: [particles] count = 0: out of range", NULL);
    free(msg);

    /* the new run writes no snapshot and no checkpoint */
    path_in(dir, sizeof dir, work, "ow-none");
    stale_copy(fin, dir, 6, 1);
    rc = tangle(&msg, "run", case_path, "-o", dir, "--overwrite", "--set", "run.snapshot_interval=0", "--set",
                "run.checkpoint_interval=0", NULL);
    free(msg);
    CHECK_ABS("--overwrite, a run without snapshots or checkpoints: exit status", rc, 0, 0);
    const char *gone[] = {"checkpoint.bin", "snapshots.pvd"};
    for (int k = 0; k < 2; k++) {
        path_in(p, sizeof p, dir, gone[k]);
        snprintf(what, sizeof what, "--overwrite: the old run's %s is gone", gone[k]);
        CHECK(what, !tg_exists(p));
    }
    CHECK_ABS("--overwrite: no stale snapshot left in snapshots/", count_snapshots(dir), 0, 0);
    path_in(p, sizeof p, dir, "notes.txt");
    CHECK("--overwrite: the user's notes.txt kept", tg_file_contains(p, "my notes"));
    path_in(p, sizeof p, dir, "snapshots/mine.txt");
    CHECK("--overwrite: the user's snapshots/mine.txt kept", tg_file_contains(p, "mine"));
    path_in(p, sizeof p, dir, "summary.txt");
    CHECK("--overwrite: the new run's summary.txt (no snapshots) written",
          tg_file_contains(p, "simulated_time_s 0.05"));

    /* the new run writes fewer snapshots than the old one left */
    path_in(dir, sizeof dir, work, "ow-fewer");
    stale_copy(fin, dir, 6, 0);
    rc = tangle(&msg, "run", case_path, "-o", dir, "--overwrite", NULL);
    free(msg);
    CHECK_ABS("--overwrite, a run with 3 snapshots over 6: exit status", rc, 0, 0);
    CHECK_ABS("--overwrite: only the new run's 3 snapshots in snapshots/", count_snapshots(dir), 3, 0);
    path_in(p, sizeof p, dir, "snapshots/snap_00000.vtp");
    CHECK("--overwrite: snap_00000.vtp is the new run's", !tg_file_contains(p, "stale"));
}

/* (4) */
static void bad_folders(void)
{
    char p[4096], need[4200], *msg;
    tg_dirstate before;
    tg_dirstate_take(&before, work);
    int rc = tangle(&msg, "run", case_path, "-o", case_path, NULL);
    snprintf(need, sizeof need, "tangle: cannot use %s as the output folder: it exists and is not a folder",
             case_path);
    expect("-o a file", rc, 2, msg, &before, work, need, NULL);
    free(msg);

    snprintf(p, sizeof p, "%s/sub", case_path);
    rc = tangle(&msg, "run", case_path, "-o", p, NULL);
    snprintf(need, sizeof need, "tangle: cannot create the output folder %s: Not a directory", p);
    expect("-o a path through a file", rc, 2, msg, &before, work, need, NULL);
    free(msg);

    char lng[1200];
    int n = snprintf(lng, sizeof lng, "%s/", work);
    memset(lng + n, 'd', sizeof lng - (size_t)n - 1);
    lng[sizeof lng - 1] = '\0';
    rc = tangle(&msg, "run", case_path, "-o", lng, NULL);
    expect("-o a name too long", rc, 2, msg, &before, work, "tangle: output folder name longer than 1023 characters",
           NULL);
    free(msg);
}

/* (5) */
static void resume(const char *fin)
{
    char dir[4096], p[4096], need[4200], *msg;
    tg_dirstate before;
    tg_dirstate_take(&before, fin);
    int rc = tangle(&msg, "resume", fin, NULL);
    snprintf(need, sizeof need, "tangle: %s holds a finished run of tiny (summary.txt, clusters.csv", fin);
    expect("resume a finished run", rc, 0, msg, &before, fin, need, "nothing to resume", NULL);
    free(msg);

    path_in(dir, sizeof dir, work, "interrupted");
    tg_dirstate_take(&before, dir);
    rc = tangle(&msg, "resume", dir, "--threads", "abc", NULL);
    expect("resume --threads abc", rc, 2, msg, &before, dir,
           "tangle: --threads expects a whole number in [0, 1024], got 'abc'", NULL);
    free(msg);

    /* the version field: after the 8-byte magic, checked before the checksum */
    path_in(dir, sizeof dir, work, "other-version");
    char from[4096];
    path_in(from, sizeof from, work, "interrupted");
    tg_copy_dir(from, dir);
    path_in(p, sizeof p, dir, "checkpoint.bin");
    size_t len;
    char *ck = tg_read_file(p, &len);
    if (ck && len > 12) {
        uint32_t v = 99;
        memcpy(ck + 8, &v, 4);
        tg_write_file(p, ck, len);
    }
    free(ck);
    tg_dirstate_take(&before, dir);
    rc = tangle(&msg, "resume", dir, NULL);
    expect("resume a checkpoint of another version", rc, 2, msg, &before, dir,
           "refused: format version 99, this tangle reads versions 1 to", NULL);
    free(msg);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (tg_make_tmpdir("tg_rundir", base, sizeof base)) {
        perror("mkdtemp");
        return 1;
    }
    printf("working in %s, program %s\n", base, tg_tangle_bin());
    snprintf(work, sizeof work, "%s/w", base);
    mkdir(work, 0777);
    snprintf(case_path, sizeof case_path, "%s/tiny.ini", work);
    tg_write_file(case_path, tiny_case, strlen(tiny_case));
    snprintf(other_path, sizeof other_path, "%s/other.ini", work);
    const char *other = "[run]\nname = other\nend_time = 0.02\nthreads = 1\n[particles]\ncount = 2\n";
    tg_write_file(other_path, other, strlen(other));

    char fin[4096], *msg;
    path_in(fin, sizeof fin, work, "finished");
    int rc = tangle(&msg, "run", case_path, "-o", fin, NULL);
    CHECK_ABS("the finished run to test against: exit status", rc, 0, 0);
    if (rc) {
        printf("%s", msg);
        free(msg);
        return tg_leave_workdir(base, check_done());
    }
    free(msg);
    CHECK_ABS("the finished run holds 3 snapshots", count_snapshots(fin), 3, 0);

    refusals(fin);
    accepted();
    overwrite(fin);
    bad_folders();
    resume(fin);
    return tg_leave_workdir(base, check_done());
}
