/* Restarts are exact and crashes leave nothing half-written (SPEC §3,
 * docs/restart.md). Everything here drives the tangle program as a user
 * would, on a small case that fills, settles and discharges (the tests' own
 * case, tg_test_case_text in spawn_util.h: 100 clusters in a 0.4 m vessel,
 * 1.6 s, a checkpoint every 0.05 s, one thread; 60 clusters and 1.3 s
 * under sanitizers):
 *
 * (1) Reference: one uninterrupted `tangle run`.
 * (2) SIGKILL: the same case is killed with SIGKILL at 6 deterministic
 *     pseudo-random wall-clock moments (3 under sanitizers; 0.08 to 0.26 of
 *     the reference's wall time apart) and carried on each time with
 *     `tangle resume DIR` (should the run end before all kills landed, a
 *     new chain starts in a fresh folder). After every kill: timeseries.csv
 *     is a byte prefix of the reference's and ends at a line end;
 *     summary.txt and clusters.csv are absent or complete (equal to the
 *     reference's); any *.tmp left is the temporary of a known output and
 *     nothing else; checkpoint.bin is there and tg_run_resume accepts it.
 *     At the end: timeseries.csv and clusters.csv bitwise equal to the
 *     reference's, summary.txt equal except its wall-clock lines
 *     (wall_time_s, sphere_steps_per_s), no *.tmp left.
 * (3) SIGINT and SIGTERM: exit status 0, "interrupted" on stderr, a
 *     checkpoint taken at the moment of the interrupt (not older than the
 *     last time-series row), no summary; resuming twice gives the same
 *     final outputs as (1).
 * (4) A bad checkpoint (one byte flipped in the middle; cut to half its
 *     length, to 8 bytes short and to 20 bytes; another format version;
 *     none at all) is refused by `tangle resume` with exit status 2 and a
 *     message that says what is wrong ("checksum"/"corrupt", "truncated",
 *     "version", "cannot open"), and the run folder is left exactly as it
 *     was (names, sizes, mtimes, content hashes). So is a folder whose
 *     timeseries.csv is shorter than the length the checkpoint recorded (as
 *     after a power cut: the time series is not fsynced); the message names
 *     timeseries.csv and says "shorter".
 */
#include "check.h"
#include "spawn_util.h"
#include "tangle.h"
#include <sys/stat.h>

/* The case: tg_test_case_text() (spawn_util.h), written to the work folder;
 * under sanitizers the same protocol, smaller. */
static const char *case_sets_san[] = {"particles.count=60", "run.end_time=1.3"};
#define NSETS_SAN (sizeof case_sets_san / sizeof case_sets_san[0])
static const double output_interval = 0.02; /* as in the case */

static char base[2048], case_path[2200];
static char *ref_ts, *ref_cl, *ref_sum;
static size_t ref_ts_len, ref_cl_len;

static void run_args(tg_args *a, const char *dir)
{
    tg_args_run(a, case_path, dir, tg_sanitized() ? (int)NSETS_SAN : 0, case_sets_san);
}

static void resume_args(tg_args *a, const char *dir)
{
    tg_args_add(a, tg_tangle_bin());
    tg_args_add(a, "resume");
    tg_args_add(a, dir);
}

static void path_in(char *out, size_t n, const char *dir, const char *name)
{
    snprintf(out, n, "%s/%s", dir, name);
}

/* Time of the last row of a time series, -1 if none. */
static double last_row_time(const char *ts, size_t n)
{
    if (n < 2)
        return -1.0;
    size_t e = n - 1; /* the final '\n' */
    size_t s = e;
    while (s > 0 && ts[s - 1] != '\n') s--;
    if (!strncmp(ts + s, "time_s", 6))
        return -1.0;
    return strtod(ts + s, NULL);
}

/* Simulated time of the checkpoint in dir, or -1 if tg_run_resume refuses it. */
static double checkpoint_time(const char *dir, tg_error *err)
{
    tg_run *run;
    memset(err, 0, sizeof *err);
    if (tg_run_resume(dir, &run, err) != TG_OK)
        return -1.0;
    double t = tg_sim_time(tg_run_sim(run));
    tg_run_free(run);
    return t;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && !strcmp(s + a - b, suffix);
}

/* What a reader finds in dir after a kill (see (2) above). */
static void check_dir_after_crash(const char *dir, const char *label)
{
    char p[4096], what[512];
    size_t n = 0;
    path_in(p, sizeof p, dir, "timeseries.csv");
    char *ts = tg_read_file(p, &n);
    snprintf(what, sizeof what, "%s: timeseries.csv (%zu bytes) is a byte prefix of the uninterrupted run's", label, n);
    CHECK(what, ts && n <= ref_ts_len && !memcmp(ts, ref_ts, n));
    snprintf(what, sizeof what, "%s: timeseries.csv ends at a line end (no half row)", label);
    CHECK(what, ts && (n == 0 || ts[n - 1] == '\n'));
    free(ts);

    path_in(p, sizeof p, dir, "summary.txt");
    char *s = tg_read_file(p, NULL);
    snprintf(what, sizeof what, "%s: summary.txt %s", label, s ? "is complete (equal to the reference but for wall time)" : "is absent");
    CHECK(what, !s || tg_summary_equal(s, ref_sum));
    free(s);

    path_in(p, sizeof p, dir, "clusters.csv");
    char *c = tg_read_file(p, &n);
    snprintf(what, sizeof what, "%s: clusters.csv %s", label, c ? "is complete (bitwise equal to the reference)" : "is absent");
    CHECK(what, !c || (n == ref_cl_len && !memcmp(c, ref_cl, n)));
    free(c);

    /* a temporary may be left by a kill in the middle of a write; it must
     * carry .tmp after the name of a known output, never a final name */
    DIR *d = opendir(dir);
    int odd = 0;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        if (!ends_with(e->d_name, ".tmp"))
            continue;
        printf("     note: %s left %s\n", label, e->d_name);
        if (strcmp(e->d_name, "checkpoint.bin.tmp") && strcmp(e->d_name, "summary.txt.tmp") &&
            strcmp(e->d_name, "clusters.csv.tmp"))
            odd++;
    }
    if (d)
        closedir(d);
    snprintf(what, sizeof what, "%s: every *.tmp is the temporary of a known output", label);
    CHECK(what, odd == 0);

    tg_error err;
    double t = checkpoint_time(dir, &err);
    snprintf(what, sizeof what, "%s: checkpoint.bin is there and accepted (t = %.4f s)%s%s", label, t,
             t < 0 ? ": " : "", t < 0 ? err.msg : "");
    CHECK(what, t >= 0.0);
}

static void check_final(const char *dir, const char *label)
{
    char p[4096], what[512];
    size_t n = 0;
    path_in(p, sizeof p, dir, "timeseries.csv");
    char *ts = tg_read_file(p, &n);
    snprintf(what, sizeof what, "%s: timeseries.csv bitwise equal to the uninterrupted run's (%zu vs %zu bytes)", label,
             ts ? n : 0, ref_ts_len);
    CHECK(what, ts && n == ref_ts_len && !memcmp(ts, ref_ts, n));
    free(ts);
    path_in(p, sizeof p, dir, "clusters.csv");
    char *c = tg_read_file(p, &n);
    snprintf(what, sizeof what, "%s: clusters.csv bitwise equal to the uninterrupted run's", label);
    CHECK(what, c && n == ref_cl_len && !memcmp(c, ref_cl, n));
    free(c);
    path_in(p, sizeof p, dir, "summary.txt");
    char *s = tg_read_file(p, NULL);
    snprintf(what, sizeof what, "%s: summary.txt equal to the uninterrupted run's but for wall_time_s, sphere_steps_per_s", label);
    CHECK(what, s && tg_summary_equal(s, ref_sum));
    free(s);
    DIR *d = opendir(dir);
    int tmp = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (ends_with(e->d_name, ".tmp")) {
            printf("     left: %s\n", e->d_name);
            tmp++;
        }
    if (d)
        closedir(d);
    snprintf(what, sizeof what, "%s: no *.tmp file left at the end", label);
    CHECK(what, tmp == 0);
}

static double lcg_uniform(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* (1) */
static double reference(const char *dir)
{
    tg_args a = {0};
    run_args(&a, dir);
    char errp[4096];
    path_in(errp, sizeof errp, base, "ref.stderr");
    double w0 = tg_wall_now();
    int rc = tg_run_cmd(&a, NULL, errp);
    double wall = tg_wall_now() - w0;
    tg_args_free(&a);
    CHECK_ABS("reference run: exit status", rc, 0, 0);
    if (rc)
        tg_print_file("     stderr: ", errp);
    char p[4096];
    path_in(p, sizeof p, dir, "timeseries.csv");
    ref_ts = tg_read_file(p, &ref_ts_len);
    path_in(p, sizeof p, dir, "clusters.csv");
    ref_cl = tg_read_file(p, &ref_cl_len);
    path_in(p, sizeof p, dir, "summary.txt");
    ref_sum = tg_read_file(p, NULL);
    CHECK("reference run: timeseries.csv, clusters.csv, summary.txt written", ref_ts && ref_cl && ref_sum);
    if (!ref_ts || !ref_cl || !ref_sum)
        return -1;
    /* the case must go through all three phases, or the test proves less */
    CHECK("reference run: the bed was opened and discharged (discharged_clusters > 0)",
          strstr(ref_sum, "\ndischarged_clusters ") && atoi(strstr(ref_sum, "\ndischarged_clusters ") + 21) > 0);
    printf("     reference: %.2f s wall, %zu bytes of time series\n", wall, ref_ts_len);
    return wall;
}

/* (2): kills at pseudo-random moments, each followed by `tangle resume`,
 * until nkill kills have landed on a running process. If the run finishes
 * first (the machine got faster than during the reference), the chain is
 * checked and another one starts in a fresh folder (at most 3). */
static void sigkill_chain(const char *kdir, double tref)
{
    const int nkill = tg_sanitized() ? 3 : 6;
    uint64_t rng = 20260214;
    char errp[4096], label[160], dir[4096], what[256];
    path_in(errp, sizeof errp, base, "kill.stderr");
    int landed = 0;
    for (int chain = 0; chain < 3 && landed < nkill; chain++) {
        snprintf(dir, sizeof dir, "%s-%d", kdir, chain);
        tg_args a = {0};
        run_args(&a, dir);
        pid_t pid = tg_spawn(&a, NULL, errp);
        tg_args_free(&a);
        int finished = 0, final_rc = -1;
        while (landed < nkill && pid > 0) {
            /* 0.08 to 0.26 of the reference's wall time: the 6 kills span
             * filling, settling and discharge */
            double delay = tref * (0.08 + 0.18 * lcg_uniform(&rng));
            tg_sleep(delay);
            kill(pid, SIGKILL);
            int st = tg_wait(pid);
            if (WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) {
                landed++;
                snprintf(label, sizeof label, "chain %d, after kill %d (%.3f s in)", chain + 1, landed, delay);
                check_dir_after_crash(dir, label);
            } else {
                finished = 1;
                final_rc = WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
                printf("     chain %d: the run ended by itself (status %d%s) before kill %d\n", chain + 1, final_rc,
                       WIFSIGNALED(st) ? ", killed by a signal" : "", landed + 1);
                break;
            }
            resume_args(&a, dir);
            pid = tg_spawn(&a, NULL, errp);
            tg_args_free(&a);
        }
        if (!finished && pid > 0) {
            int st = tg_wait(pid);
            final_rc = WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
        }
        snprintf(what, sizeof what, "SIGKILL chain %d: the last `tangle resume` exits with status 0", chain + 1);
        CHECK_ABS(what, final_rc, 0, 0);
        if (final_rc)
            tg_print_file("     stderr: ", errp);
        snprintf(label, sizeof label, "SIGKILL chain %d (%d kills so far) + resume", chain + 1, landed);
        check_final(dir, label);
        if (final_rc)
            break; /* a crash: another chain would only repeat it */
    }
    snprintf(what, sizeof what, "SIGKILL: %d of %d kills landed while the run was running", landed, nkill);
    CHECK(what, landed >= nkill);
}

/* Sends sig delay seconds after the run in dir has started stepping (its
 * timeseries.csv changed: before that a signal may land before the program
 * has installed its handler, where it kills it, which is not what is under
 * test here); returns the exit status (128 + signal if killed). */
static int interrupt_after(tg_args *a, const char *dir, double delay, int sig, const char *errp)
{
    char ts[4096];
    path_in(ts, sizeof ts, dir, "timeseries.csv");
    struct stat st0;
    int had = stat(ts, &st0) == 0;
    pid_t pid = tg_spawn(a, NULL, errp);
    if (pid < 0)
        return -1;
    for (double waited = 0.0; waited < 60.0; waited += 0.002) {
        struct stat st1;
        if (stat(ts, &st1) == 0 &&
            (!had || st1.st_size != st0.st_size || st1.st_mtim.tv_sec != st0.st_mtim.tv_sec ||
             st1.st_mtim.tv_nsec != st0.st_mtim.tv_nsec))
            break;
        tg_sleep(0.002);
    }
    tg_sleep(delay);
    kill(pid, sig);
    int st = tg_wait(pid);
    return WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
}

static void check_interrupted(const char *dir, const char *errp, const char *label)
{
    char p[4096], what[512];
    snprintf(what, sizeof what, "%s: stderr says interrupted and how to resume", label);
    CHECK(what, tg_file_contains(errp, "interrupted") && tg_file_contains(errp, "tangle resume"));
    path_in(p, sizeof p, dir, "summary.txt");
    snprintf(what, sizeof what, "%s: no summary.txt (the run is not finished)", label);
    CHECK(what, !tg_exists(p));
    path_in(p, sizeof p, dir, "clusters.csv");
    snprintf(what, sizeof what, "%s: no clusters.csv (the run is not finished)", label);
    CHECK(what, !tg_exists(p));
    tg_error err;
    double t = checkpoint_time(dir, &err);
    snprintf(what, sizeof what, "%s: checkpoint.bin accepted%s%s", label, t < 0 ? ": " : "", t < 0 ? err.msg : "");
    CHECK(what, t >= 0.0);
    size_t n = 0;
    path_in(p, sizeof p, dir, "timeseries.csv");
    char *ts = tg_read_file(p, &n);
    double tl = ts ? last_row_time(ts, n) : -1.0;
    free(ts);
    /* the checkpoint is taken at the top of the step loop when the flag is
     * seen, after the last row: not older than it, and less than one output
     * interval newer (a periodic checkpoint could be up to 0.05 s older) */
    snprintf(what, sizeof what, "%s: checkpoint at the interrupt: t_ckpt - t_last_row = %.6f s in [0, %g]", label,
             t - tl, output_interval);
    CHECK(what, t >= 0 && tl >= 0 && t - tl >= -1e-12 && t - tl <= output_interval + 1e-9);
    check_dir_after_crash(dir, label);
}

/* (3); leaves a copy of the interrupted folder in keep for (4) */
static void interrupts(const char *dir, const char *keep, double tref)
{
    char errp[4096];
    path_in(errp, sizeof errp, base, "int.stderr");
    tg_args a = {0};
    run_args(&a, dir);
    /* early enough that a run timed while the machine was busier still cannot
     * finish first */
    int rc = interrupt_after(&a, dir, 0.15 * tref, SIGINT, errp);
    tg_args_free(&a);
    CHECK_ABS("SIGINT: exit status", rc, 0, 0);
    if (rc)
        tg_print_file("     stderr: ", errp);
    check_interrupted(dir, errp, "after SIGINT");
    tg_copy_dir(dir, keep);

    resume_args(&a, dir);
    rc = interrupt_after(&a, dir, 0.05 * tref, SIGTERM, errp);
    CHECK_ABS("SIGTERM during `tangle resume`: exit status", rc, 0, 0);
    if (rc)
        tg_print_file("     stderr: ", errp);
    check_interrupted(dir, errp, "after SIGTERM");

    rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    CHECK_ABS("resume after the interrupts: exit status", rc, 0, 0);
    if (rc)
        tg_print_file("     stderr: ", errp);
    check_final(dir, "SIGINT + SIGTERM + resume");
}

typedef enum { FLIP, CUT_HALF, CUT_TAIL, CUT_20, VERSION, MISSING, TS_SHORT } damage;

/* (4) */
static void refuse(const char *keep, damage how, const char *name, const char *need1, const char *need2)
{
    char dir[4096], p[4096], errp[4096], what[512];
    snprintf(dir, sizeof dir, "%s/bad-%s", base, name);
    tg_rm_rf(dir);
    tg_copy_dir(keep, dir);
    /* TS_SHORT damages the time series instead: shorter than the length the
     * checkpoint recorded, as after a power cut (the file is not fsynced) */
    path_in(p, sizeof p, dir, how == TS_SHORT ? "timeseries.csv" : "checkpoint.bin");
    size_t n = 0;
    unsigned char *ck = (unsigned char *)tg_read_file(p, &n);
    if (!ck || n < 64) {
        CHECK("refusal tests: a checkpoint to damage", 0);
        free(ck);
        return;
    }
    switch (how) {
    case FLIP: ck[n / 2] ^= 0x5a; break;
    case CUT_HALF: n /= 2; break;
    case CUT_TAIL: n -= 8; break;
    case CUT_20: n = 20; break;
    case VERSION: { /* uint32 after the 8-byte magic; nothing recomputed */
        uint32_t v;
        memcpy(&v, ck + 8, 4);
        v += 1;
        memcpy(ck + 8, &v, 4);
        break;
    }
    case MISSING: break;
    case TS_SHORT: n /= 2; break;
    }
    if (how == MISSING) remove(p);
    else tg_write_file(p, ck, n);
    free(ck);
    /* mtimes must be able to differ if anything writes */
    tg_sleep(0.02);
    tg_dirstate before, after;
    tg_dirstate_take(&before, dir);
    snprintf(errp, sizeof errp, "%s/bad-%s.stderr", base, name);
    tg_args a = {0};
    resume_args(&a, dir);
    int rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    tg_dirstate_take(&after, dir);
    char *msg = tg_read_file(errp, NULL);
    if (msg) {
        char *nl = strchr(msg, '\n');
        if (nl) *nl = '\0';
    }
    printf("     %s: %s\n", name, msg ? msg : "(no stderr)");
    snprintf(what, sizeof what, "checkpoint %s: `tangle resume` exit status", name);
    CHECK_ABS(what, rc, 2, 0);
    const char *file = how == TS_SHORT ? "timeseries.csv" : "checkpoint.bin";
    snprintf(what, sizeof what, "checkpoint %s: message names %s and says '%s'%s%s%s", name, file, need1,
             need2 ? " and '" : "", need2 ? need2 : "", need2 ? "'" : "");
    CHECK(what, msg && strstr(msg, file) && strstr(msg, need1) && (!need2 || strstr(msg, need2)));
    snprintf(what, sizeof what, "checkpoint %s: run folder untouched (names, sizes, mtimes, hashes)", name);
    CHECK(what, tg_dirstate_same(&before, &after));
    free(msg);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0); /* the log survives a crash */
    if (tg_make_tmpdir("tg_restart", base, sizeof base)) {
        perror("mkdtemp");
        return 1;
    }
    printf("working in %s, program %s%s\n", base, tg_tangle_bin(), tg_sanitized() ? " (sanitized: smaller case, 3 kills)" : "");
    if (tg_write_test_case(base, case_path, sizeof case_path)) {
        CHECK("writing the case file", 0);
        return check_done();
    }
    char ref[4096], kd[4096], id[4096], keep[4096];
    path_in(ref, sizeof ref, base, "ref");
    path_in(kd, sizeof kd, base, "killed");
    path_in(id, sizeof id, base, "interrupted");
    path_in(keep, sizeof keep, base, "interrupted-copy");

    double tref = reference(ref);
    if (tref < 0)
        return check_done();
    sigkill_chain(kd, tref);
    interrupts(id, keep, tref);

    refuse(keep, FLIP, "byte-flipped", "checksum", "corrupt");
    refuse(keep, CUT_HALF, "cut-to-half", "truncated", NULL);
    refuse(keep, CUT_TAIL, "cut-8-bytes-short", "truncated", NULL);
    refuse(keep, CUT_20, "cut-to-20-bytes", "truncated", NULL);
    refuse(keep, VERSION, "other-version", "version", NULL);
    refuse(keep, MISSING, "missing", "cannot open", NULL);
    /* not padded with NUL bytes up to the recorded length, not silently
     * shortened: refused */
    refuse(keep, TS_SHORT, "with-time-series-cut-short", "shorter", NULL);

    return tg_leave_workdir(base, check_done());
}
