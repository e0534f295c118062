/* tangle study and tangle gather on a tiny study (docs/study-files.md):
 * two small cases of the tests' own bed, u(2:6,90) and u(3:4,60).
 *
 * (1) `tangle study` is killed (SIGKILL) while the first run is going,
 *     after its first checkpoint; run again, it resumes that run from its
 *     checkpoint (study.txt says so) and runs the second; the resumed run's
 *     timeseries.csv and clusters.csv are byte for byte those of the same
 *     case run uninterrupted with `tangle run`.
 * (2) Run a third time it does nothing: every run is done, no file changes.
 * (3) With a key of [all] changed, it refuses (exit 2), naming the key's
 *     old value, and changes nothing.
 * (4) With the run folders gone (a fresh checkout has only the copies kept
 *     with the results), `tangle study --list` says every run is done.
 * (5) `tangle gather`: results.csv has a row per run whose numbers equal
 *     the run's own summary.txt (bed height, packing, t50, fractions at 5 s
 *     and at the end, the 20-80 % rate, settled entanglement, arch), and
 *     whose steady-window rate equals the count of exit times in the
 *     window over its length, counted here from clusters.csv; groups.csv
 *     has the two cases; the figures are written.
 */
#include "check.h"
#include "spawn_util.h"
#include <signal.h>
#include <stdlib.h>
#include <string.h>

static char base[1024];

static void path_in(char *out, size_t n, const char *a, const char *b) { snprintf(out, n, "%s/%s", a, b); }

static int study_cmd(const char *cmd, const char *study, const char *extra, const char *err_path)
{
    tg_args a = {0};
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, cmd);
    tg_args_add(&a, study);
    if (extra)
        tg_args_add(&a, extra);
    int rc = tg_run_cmd(&a, NULL, err_path);
    tg_args_free(&a);
    return rc;
}

static int write_study(const char *path, const char *case_path, const char *count)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[study]\nname = tiny\nruns = %s/runs\nresults = %s/results\nthreads = 2\nwindow_start = 0.05\n"
             "\n[all]\nrun.checkpoint_interval = 0.05\nparticles.count = %s\n"
             "\n[a]\ncase = %s\n\n[b]\ncase = %s\nparticles.shapes = u(3:4,60)\n",
             base, base, count, case_path, case_path);
    return tg_write_file(path, text, strlen(text));
}

/* "key value" of a summary text. */
static double sval(const char *text, const char *key)
{
    size_t l = strlen(key);
    for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
        if (!strncmp(p, key, l) && p[l] == ' ')
            return p[l + 1] == '-' ? NAN : atof(p + l + 1);
    return NAN;
}

/* Field k of a CSV line (quoted fields hold commas). */
static void field(const char *line, int k, char *out, size_t n)
{
    int f = 0, q = 0;
    size_t m = 0;
    for (const char *p = line; *p && *p != '\n'; p++) {
        if (*p == '"') { q = !q; continue; }
        if (*p == ',' && !q) { if (f++ == k) break; continue; }
        if (f == k && m + 1 < n) out[m++] = *p;
    }
    out[m] = '\0';
}

static int column(const char *header, const char *name)
{
    char f[128];
    for (int k = 0; k < 64; k++) {
        field(header, k, f, sizeof f);
        if (!strcmp(f, name))
            return k;
    }
    return -1;
}

static double num(const char *line, const char *header, const char *name)
{
    char f[128];
    int k = column(header, name);
    if (k < 0)
        return -999.0;
    field(line, k, f, sizeof f);
    return !strcmp(f, "-") ? NAN : atof(f);
}

/* NAN equal to NAN; else within rel */
static void check_same(const char *what, double got, double want, double rel)
{
    if (isnan(want) && isnan(got)) {
        char m[300];
        snprintf(m, sizeof m, "%s: '-' in both", what);
        CHECK(m, 1);
        return;
    }
    CHECK_REL(what, got, want, rel);
}

int main(void)
{
    char case_path[1200], study[1200], errp[1200], dir_a[1200], kept_a[1200], p[1400];
    if (tg_make_tmpdir("study", base, sizeof base) || tg_write_test_case(base, case_path, sizeof case_path)) {
        printf("FAIL cannot set up the work folder\n");
        return 1;
    }
    path_in(study, sizeof study, base, "tiny.ini");
    path_in(errp, sizeof errp, base, "stderr.txt");
    snprintf(dir_a, sizeof dir_a, "%s/runs/a-s1", base);
    snprintf(kept_a, sizeof kept_a, "%s/results/runs/a-s1", base);
    write_study(study, case_path, "50");

    /* (1) killed after run a's first checkpoint, then resumed */
    tg_args a = {0};
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, "study");
    tg_args_add(&a, study);
    pid_t pid = tg_spawn(&a, NULL, errp);
    tg_args_free(&a);
    snprintf(p, sizeof p, "%s/checkpoint.bin", dir_a);
    double t0 = tg_wall_now();
    while (!tg_exists(p) && tg_wall_now() - t0 < 300)
        tg_sleep(0.01);
    tg_sleep(0.2);
    kill(pid, SIGKILL);
    tg_wait(pid);
    snprintf(p, sizeof p, "%s/summary.txt", dir_a);
    CHECK("(1) killed while run a was going (no summary yet)", !tg_exists(p));
    CHECK("(1) tangle study again: exit 0", study_cmd("study", study, NULL, errp) == 0);
    snprintf(p, sizeof p, "%s/study.txt", dir_a);
    CHECK("(1) run a's study.txt records the resume", tg_file_contains(p, "resumed at t = "));
    CHECK("(1) ... and the finish", tg_file_contains(p, "finished with commit "));
    char ref[1200];
    snprintf(ref, sizeof ref, "%s/ref", base);
    const char *sets[] = {"run.checkpoint_interval=0.05", "particles.count=50", "run.name=a", "run.seed=1"};
    tg_args_run(&a, case_path, ref, 4, sets);
    CHECK("(1) the same case uninterrupted (tangle run)", tg_run_cmd(&a, NULL, NULL) == 0);
    tg_args_free(&a);
    const char *same_files[] = {"timeseries.csv", "clusters.csv"};
    for (int k = 0; k < 2; k++) {
        char x[1400], y[1400], m[200];
        size_t nx = 0, ny = 0;
        path_in(x, sizeof x, kept_a, same_files[k]);
        path_in(y, sizeof y, ref, same_files[k]);
        char *cx = tg_read_file(x, &nx), *cy = tg_read_file(y, &ny);
        snprintf(m, sizeof m, "(1) resumed run's %s is byte for byte the uninterrupted one's", same_files[k]);
        CHECK(m, cx && cy && nx == ny && !memcmp(cx, cy, nx));
        free(cx);
        free(cy);
    }

    /* (2) nothing to do */
    tg_dirstate before, after;
    tg_dirstate_take(&before, base);
    CHECK("(2) tangle study a third time: exit 0", study_cmd("study", study, NULL, errp) == 0);
    tg_dirstate_take(&after, base);
    /* its stderr file is rewritten by the call itself: compare without it */
    int same = 1;
    for (int k = 0, j = 0; k < before.n && j < after.n; k++, j++) {
        if (!strcmp(before.e[k].name, "stderr.txt"))
            continue;
        same &= !strcmp(before.e[k].name, after.e[j].name) && before.e[k].hash == after.e[j].hash &&
                before.e[k].mtime_ns == after.e[j].mtime_ns;
    }
    CHECK("(2) ... every run done, no file changed", same && before.n == after.n);
    CHECK("(2) ... and it says so", tg_file_contains(errp, "a-s1: done") && tg_file_contains(errp, "b-s1: done"));

    /* (3) another case under the same names */
    write_study(study, case_path, "45");
    tg_dirstate_take(&before, base);
    CHECK_ABS("(3) a changed key: exit 2", study_cmd("study", study, NULL, errp), 2, 0);
    tg_print_file("     ", errp);
    CHECK("(3) ... naming the run's folder and the old value",
          tg_file_contains(errp, "holds results of another case") && tg_file_contains(errp, "[particles] count = 50"));
    write_study(study, case_path, "50");
    tg_dirstate_take(&after, base);
    int unchanged = 1;
    for (int k = 0; k < before.n && k < after.n; k++)
        if (strcmp(before.e[k].name, "stderr.txt") && strcmp(before.e[k].name, "tiny.ini"))
            unchanged &= before.e[k].hash == after.e[k].hash && before.e[k].mtime_ns == after.e[k].mtime_ns;
    CHECK("(3) ... and nothing changed", unchanged && before.n == after.n);

    /* (4) a fresh checkout: only the kept copies */
    snprintf(p, sizeof p, "%s/runs", base);
    tg_rm_rf(p);
    char out[1200];
    path_in(out, sizeof out, base, "list.txt");
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, "study");
    tg_args_add(&a, study);
    tg_args_add(&a, "--list");
    CHECK("(4) tangle study --list without the run folders: exit 0", tg_run_cmd(&a, out, errp) == 0);
    tg_args_free(&a);
    char *list = tg_read_file(out, NULL);
    int done = 0;
    for (const char *q = list; q && (q = strstr(q, " done")); q++)
        done++;
    CHECK_ABS("(4) ... both runs done", done, 2, 0);
    free(list);

    /* (5) gather */
    CHECK("(5) tangle gather: exit 0", study_cmd("gather", study, NULL, errp) == 0);
    snprintf(p, sizeof p, "%s/results/results.csv", base);
    char *csv = tg_read_file(p, NULL);
    CHECK("(5) results.csv written", csv != NULL);
    const char *names[2] = {"a-s1", "b-s1"};
    for (int r = 0; csv && r < 2; r++) {
        const char *line = NULL;
        for (const char *q = strchr(csv, '\n'); q && *++q; q = strchr(q, '\n'))
            if (!strncmp(q, names[r], 4) && q[4] == ',')
                line = q;
        char m[300];
        snprintf(m, sizeof m, "(5) %s: a row", names[r]);
        CHECK(m, line != NULL);
        if (!line)
            continue;
        char sp[1400];
        snprintf(sp, sizeof sp, "%s/results/runs/%s/summary.txt", base, names[r]);
        char *sum = tg_read_file(sp, NULL);
        struct { const char *col, *key; } pairs[] = {
            {"settled_bed_height_m", "settled_bed_height_m"}, {"packing_fraction", "settled_packing_fraction"},
            {"t50_s", "time_to_50pc_s"}, {"t90_s", "time_to_90pc_s"},
            {"discharged_fraction_5s", "discharged_fraction_5s"},
            {"discharged_fraction_end", "discharged_fraction_end"},
            {"rate_20_80_clusters_per_s", "mean_discharge_rate_clusters_per_s"},
            {"rate_first_10s_clusters_per_s", "rate_first_10s_clusters_per_s"},
            {"settled_entangled_mean", "settled_entangled_mean"},
            {"clusters", "settled_clusters"}, {"outlet_m", "outlet_diameter_m"}};
        for (size_t k = 0; k < sizeof pairs / sizeof *pairs; k++) {
            snprintf(m, sizeof m, "(5) %s: %s = summary's %s", names[r], pairs[k].col, pairs[k].key);
            check_same(m, num(line, csv, pairs[k].col), sval(sum, pairs[k].key), 1e-5);
        }
        /* the window's rate, counted here */
        snprintf(sp, sizeof sp, "%s/results/runs/%s/clusters.csv", base, names[r]);
        char *cl = tg_read_file(sp, NULL);
        double w0 = num(line, csv, "window_start_s"), w1 = num(line, csv, "window_end_s");
        int ex = column(cl ? cl : "", "exit_time_s"), in = 0;
        double last = -1.0;
        for (const char *q = cl ? strchr(cl, '\n') : NULL; q && *++q; q = strchr(q, '\n')) {
            char f[64];
            field(q, ex, f, sizeof f);
            in += f[0] && atof(f) > w0 && atof(f) <= w1;
            if (f[0] && atof(f) > last)
                last = atof(f);
        }
        snprintf(m, sizeof m, "(5) %s: the window [%g, %g] s holds exits (the test tests something)", names[r], w0, w1);
        CHECK(m, in > 5);
        snprintf(m, sizeof m, "(5) %s: rate_window = exits in the window / its length", names[r]);
        CHECK_REL(m, num(line, csv, "rate_window_clusters_per_s"), in / (w1 - w0), 1e-5);
        snprintf(m, sizeof m, "(5) %s: last_exit_s = the latest exit of clusters.csv", names[r]);
        CHECK_REL(m, num(line, csv, "last_exit_s"), last, 1e-5);
        snprintf(m, sizeof m, "(5) %s: the window ends at the run's end or at 80 %% out", names[r]);
        CHECK(m, w1 <= sval(sum, "time_after_opening_s") + 1e-9);
        free(cl);
        free(sum);
    }
    free(csv);
    snprintf(p, sizeof p, "%s/results/groups.csv", base);
    char *groups = tg_read_file(p, NULL);
    int lines = 0;
    for (const char *q = groups; q && (q = strchr(q, '\n')); q++)
        lines++;
    CHECK_ABS("(5) groups.csv: a header and the two cases", lines, 3, 0);
    free(groups);
    const char *figs[] = {"resident-u-2-6-out0.36.png", "resident-u-3-4-out0.36.png", "rate-vs-angle-u.png",
                          "settled-u-2-6.png", "settled-u-3-4.png"};
    for (size_t k = 0; k < sizeof figs / sizeof *figs; k++) {
        char m[300];
        snprintf(p, sizeof p, "%s/results/%s", base, figs[k]);
        snprintf(m, sizeof m, "(5) figure %s written", figs[k]);
        size_t n = 0;
        char *png = tg_read_file(p, &n);
        CHECK(m, png && n > 1000 && !memcmp(png, "\x89PNG", 4));
        free(png);
    }
    return tg_leave_workdir(base, check_done());
}
