/* tangle study: run every run of a study file, one after another, skipping
 * the finished ones and resuming the interrupted ones from their
 * checkpoints (docs/study-files.md). */
#include "cli.h"
#include "study.h"
#include "rundir.h"
#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

extern const char tg_cli_commit[];

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static int exists(const char *dir, const char *file)
{
    char p[2300];
    snprintf(p, sizeof p, "%s/%s", dir, file);
    struct stat st;
    return stat(p, &st) == 0;
}

/* The value of "key value" in DIR/study.txt, "" if none. */
static void record_value(const char *dir, const char *key, char *out, size_t n)
{
    char p[2300], line[1024];
    out[0] = '\0';
    snprintf(p, sizeof p, "%s/study.txt", dir);
    FILE *f = fopen(p, "r");
    size_t l = strlen(key);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, l) && line[l] == ' ') {
            line[strcspn(line, "\n")] = '\0';
            snprintf(out, n, "%s", line + l + 1);
            break;
        }
    if (f)
        fclose(f);
}

/* The first key whose value differs between DIR/case.ini and the case now,
 * to say what changed ("" if none found). */
static void changed_key(const char *dir, const tg_case *c, char *out, size_t n)
{
    char p[2300];
    out[0] = '\0';
    snprintf(p, sizeof p, "%s/case.ini", dir);
    FILE *f = fopen(p, "r");
    char *now = tg_case_to_text(c);
    char line[4096], sec[64] = "";
    while (f && now && fgets(line, sizeof line, f)) {
        if (line[0] == '[') {
            snprintf(sec, sizeof sec, "%.*s", (int)strcspn(line + 1, "]"), line + 1);
            continue;
        }
        if (!strchr(line, '=') || strstr(now, line))
            continue;
        line[strcspn(line, "\n")] = '\0';
        if (!strncmp(line, "threads", 7) || !strncmp(line, "progress_interval", 17) ||
            !strncmp(line, "checkpoint_interval", 19) || !strncmp(line, "snapshot_interval", 17))
            continue;
        snprintf(out, n, "[%s] %s", sec, line);
        break;
    }
    if (f)
        fclose(f);
    free(now);
}

static int append_record(const char *dir, const char *text)
{
    char p[2300];
    snprintf(p, sizeof p, "%s/study.txt", dir);
    FILE *f = fopen(p, "a");
    if (!f)
        return -1;
    int bad = fputs(text, f) < 0;
    bad |= fflush(f) != 0 || fsync(fileno(f)) != 0;
    return fclose(f) != 0 || bad ? -1 : 0;
}

/* The copy of a finished run that the study keeps with its results (small
 * files only; the run folders hold checkpoints and snapshots, which are
 * never kept): RESULTS/runs/NAME-sSEED. */
static void kept_dir(const study *s, const char *dir, char *out, size_t n)
{
    const char *base = strrchr(dir, '/');
    snprintf(out, n, "%s/runs/%s", s->results_dir, base ? base + 1 : dir);
}

static const char *kept_files[] = {"study.txt", "case.ini", "timeseries.csv", "clusters.csv", "summary.txt"};

/* Copies one file into place through a temporary name. */
static int copy_file(const char *from, const char *to)
{
    char tmp[2400];
    snprintf(tmp, sizeof tmp, "%s.tmp", to);
    FILE *in = fopen(from, "rb"), *out = in ? fopen(tmp, "wb") : NULL;
    int bad = !in || !out;
    char buf[65536];
    size_t n;
    while (!bad && (n = fread(buf, 1, sizeof buf, in)) > 0)
        bad = fwrite(buf, 1, n, out) != n;
    if (in) {
        bad |= ferror(in);
        fclose(in);
    }
    if (out) {
        bad |= fflush(out) != 0 || fsync(fileno(out)) != 0;
        bad |= fclose(out) != 0;
    }
    if (bad || rename(tmp, to) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

/* Keeps a finished run: its small files, summary.txt last (the copy is
 * whole when it has a summary), and a picture of its settled bed. */
static int keep_run(const study *s, const char *dir)
{
    char kd[2300], from[2400], to[2400];
    kept_dir(s, dir, kd, sizeof kd);
    if (tg_mkdir_p(kd)) {
        fprintf(stderr, "tangle study: cannot create %s: %s\n", kd, strerror(errno));
        return -1;
    }
    for (size_t k = 0; k < sizeof kept_files / sizeof *kept_files; k++) {
        snprintf(from, sizeof from, "%s/%s", dir, kept_files[k]);
        snprintf(to, sizeof to, "%s/%s", kd, kept_files[k]);
        if (copy_file(from, to)) {
            fprintf(stderr, "tangle study: cannot copy %s to %s: %s\n", from, to, strerror(errno));
            return -1;
        }
    }
    /* the settled bed's cut through the axis (the paper's Figure 3), from
     * the snapshot taken at the opening; a run that never opened has none */
    char t_open[64] = "", zmax[64] = "";
    snprintf(from, sizeof from, "%s/summary.txt", dir);
    FILE *f = fopen(from, "r");
    char line[1024];
    while (f && fgets(line, sizeof line, f)) {
        if (!strncmp(line, "time_open_s ", 12))
            snprintf(t_open, sizeof t_open, "%.*s", (int)strcspn(line + 12, "\n"), line + 12);
        if (!strncmp(line, "settled_bed_height_m ", 21)) /* the picture to a third above the bed */
            snprintf(zmax, sizeof zmax, "%.4g", 1.33 * atof(line + 21));
    }
    if (f)
        fclose(f);
    if (t_open[0] && t_open[0] != '-' && atof(zmax) > 0.0) {
        snprintf(to, sizeof to, "%s/settled.png", kd);
        char *av[] = {(char *)dir, "--time", t_open, "-o", to, "--height", "600", "--zmax", zmax, NULL};
        if (cmd_render(9, av) != 0)
            fprintf(stderr, "tangle study: no picture of %s's settled bed\n", dir);
    }
    return 0;
}

typedef enum { RUN_NEW, RUN_RESUME, RUN_DONE, RUN_RESTART, RUN_BUSY } run_state;

/* The run's lock: held while a process works on it, so that two `tangle
 * study` of one study share its runs. The descriptor, or -1 if another
 * process holds it (or on error, with errno set). */
static int lock_run(const char *dir)
{
    char p[2300];
    snprintf(p, sizeof p, "%s/study.lock", dir);
    int fd = open(p, O_RDWR | O_CREAT, 0644);
    if (fd < 0)
        return -1;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

static int busy(const char *dir)
{
    char p[2300];
    snprintf(p, sizeof p, "%s/study.lock", dir);
    int fd = open(p, O_RDWR);
    if (fd < 0)
        return 0;
    int held = flock(fd, LOCK_EX | LOCK_NB) != 0;
    close(fd);
    return held;
}

/* What the folder of a run holds, checked against the case it must hold.
 * -1 after printing why it cannot be used. */
static int check_record(const study *s, int r, const tg_case *c, const char *dir);

static int state_of(const study *s, int r, const tg_case *c, const char *dir, int mine, run_state *out)
{
    struct stat st;
    char kd[2300];
    kept_dir(s, dir, kd, sizeof kd);
    if (exists(kd, "summary.txt")) { /* kept with the results: done, if it is this case */
        if (check_record(s, r, c, kd))
            return -1;
        *out = RUN_DONE;
        return 0;
    }
    if (stat(dir, &st) != 0) {
        *out = RUN_NEW;
        return 0;
    }
    if (!mine && busy(dir)) {
        *out = RUN_BUSY;
        return 0;
    }
    char hash[64];
    record_value(dir, "case_hash", hash, sizeof hash);
    if (!hash[0] && mine) { /* made by this process a moment ago */
        *out = RUN_NEW;
        return 0;
    }
    if (!hash[0]) {
        fprintf(stderr, "tangle: %s: [%s]: %s exists but is not a run of this study (no study.txt); "
                        "move it away or set [study] runs to another folder\n", s->path, s->run[r].name, dir);
        return -1;
    }
    if (check_record(s, r, c, dir))
        return -1;
    if (exists(dir, "clusters.csv") && exists(dir, "summary.txt"))
        *out = RUN_DONE;
    else if (exists(dir, "checkpoint.bin"))
        *out = RUN_RESUME;
    else
        *out = RUN_RESTART; /* cut off before its first checkpoint */
    return 0;
}

/* 0 if DIR/study.txt records this study and this case; else -1 after
 * saying what differs. */
static int check_record(const study *s, int r, const tg_case *c, const char *dir)
{
    char hash[64], want[64], study_name[256];
    record_value(dir, "case_hash", hash, sizeof hash);
    record_value(dir, "study", study_name, sizeof study_name);
    snprintf(want, sizeof want, "%016" PRIx64, tg_case_hash(c));
    if (strcmp(hash, want) || strcmp(study_name, s->name)) {
        char what[600];
        changed_key(dir, c, what, sizeof what);
        fprintf(stderr, "tangle: %s: [%s]: %s holds results of another case (study %s, case hash %s; "
                        "the study now gives %s%s%s); give the run another name, or remove the folder "
                        "to run it again\n", s->path, s->run[r].name, dir, study_name, hash, want,
                what[0] ? ": it had " : "", what);
        return -1;
    }
    return 0;
}

static int usage(void)
{
    fprintf(stderr, "usage: tangle study STUDY.ini [--threads N] [--list] [--only RUN]...\n"
                    "  runs every run of the study in turn: skips the finished ones, resumes the\n"
                    "  interrupted ones from their checkpoints (docs/study-files.md)\n"
                    "  --threads N: threads for each run (default: the study's [study] threads)\n"
                    "  --list:      print each run's folder and state, run nothing\n"
                    "  --only RUN:  only the run [RUN] (all its seeds); may be given again\n");
    return 2;
}

int cmd_study(int argc, char **argv)
{
    const char *path = NULL, *tv = NULL, *only[STUDY_MAX_RUNS];
    int threads = -1, list = 0, nonly = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--threads")) {
            const char *v = cli_value("study", argc, argv, &i, "a thread count", &tv);
            if (!v || cli_parse_int("--threads", v, 0, 1024, &threads))
                return 2;
        } else if (!strcmp(argv[i], "--list")) {
            list = 1;
        } else if (!strcmp(argv[i], "--only")) {
            if (!(only[nonly] = cli_value("study", argc, argv, &i, "a run's name", NULL)))
                return 2;
            if (++nonly == STUDY_MAX_RUNS) {
                fprintf(stderr, "tangle study: more than %d --only\n", STUDY_MAX_RUNS);
                return 2;
            }
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle study: unknown option %s\n", argv[i]);
            return usage();
        } else if (!path) {
            path = argv[i];
        } else {
            return usage();
        }
    }
    if (!path)
        return usage();
    study *s = malloc(sizeof *s);
    if (!s || study_load(path, s)) {
        free(s);
        return 2;
    }
    if (threads < 0)
        threads = s->threads;
    /* --only: keep the runs named, in the study's order */
    if (nonly) {
        int keep = 0;
        for (int k = 0; k < nonly; k++) {
            int found = 0;
            for (int r = 0; r < s->nruns; r++)
                found |= !strcmp(s->run[r].name, only[k]);
            if (!found) {
                fprintf(stderr, "tangle study: --only %s: %s has no run [%s]\n", only[k], path, only[k]);
                free(s);
                return 2;
            }
        }
        for (int r = 0; r < s->nruns; r++) {
            int want = 0;
            for (int k = 0; k < nonly; k++)
                want |= !strcmp(s->run[r].name, only[k]);
            if (want)
                s->run[keep++] = s->run[r];
        }
        s->nruns = keep;
    }
    /* every folder checked before anything runs: nothing is mixed, nothing
     * half-started */
    int total = 0, rc = 0;
    for (int r = 0; r < s->nruns; r++)
        for (int k = 0; k < s->run[r].nseeds; k++, total++) {
            tg_case c;
            char dir[2048];
            run_state st;
            if (study_case(s, r, k, &c, dir, sizeof dir) || state_of(s, r, &c, dir, 0, &st))
                rc = 2;
            else if (list)
                printf("%-40s %s\n", dir, st == RUN_DONE ? "done" : st == RUN_RESUME ? "interrupted (resumes)"
                                          : st == RUN_RESTART ? "cut off before its first checkpoint (starts again)"
                                          : st == RUN_BUSY    ? "running in another process"
                                                              : "not started");
        }
    if (rc || list) {
        free(s);
        return rc;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    int n = 0;
    for (int r = 0; r < s->nruns && !stop_requested && rc == 0; r++)
        for (int k = 0; k < s->run[r].nseeds && !stop_requested && rc == 0; k++) {
            n++;
            tg_case c;
            char dir[2048], rec[4096];
            run_state st;
            if (study_case(s, r, k, &c, dir, sizeof dir) || state_of(s, r, &c, dir, 0, &st)) {
                rc = 2;
                break;
            }
            char kd[2300];
            kept_dir(s, dir, kd, sizeof kd);
            if (st == RUN_DONE && !exists(kd, "summary.txt") && keep_run(s, dir)) {
                rc = 1;
                break;
            }
            if (st == RUN_DONE || st == RUN_BUSY) {
                fprintf(stderr, "tangle study: [%d/%d] %s: %s\n", n, total, dir,
                        st == RUN_DONE ? "done" : "running in another process");
                continue;
            }
            if (st == RUN_NEW && tg_mkdir_p(dir)) {
                fprintf(stderr, "tangle study: cannot create %s: %s\n", dir, strerror(errno));
                rc = 1;
                break;
            }
            int lock = lock_run(dir);
            if (lock < 0) { /* taken since the check */
                fprintf(stderr, "tangle study: [%d/%d] %s: running in another process\n", n, total, dir);
                continue;
            }
            /* look again now that it is ours: another process may have
             * finished it since the check */
            if (state_of(s, r, &c, dir, 1, &st) || st == RUN_DONE) {
                close(lock);
                if (st != RUN_DONE)
                    rc = 2;
                continue;
            }
            tg_run *run = NULL;
            tg_error err = {0};
            tg_status ts;
            if (st == RUN_RESUME) {
                ts = tg_run_resume(dir, &run, &err);
                snprintf(rec, sizeof rec, "commit %s resumed at t = %.6f s\n", tg_cli_commit,
                         run ? tg_sim_time(tg_run_sim(run)) : 0.0);
            } else {
                /* what a run cut off before its first checkpoint left
                 * (study.txt and the lock are not a run's files: kept) */
                if (st == RUN_RESTART && tg_rundir_prepare(dir, 1, &err) != TG_OK) {
                    fprintf(stderr, "tangle study: %s\n", err.msg);
                    close(lock);
                    rc = 2;
                    break;
                }
                if (!exists(dir, "study.txt"))
                    snprintf(rec, sizeof rec, "study %s\nrun %s\nseed %ld\ncase %s\ncase_hash %016" PRIx64 "\n",
                             s->name, s->run[r].name, c.seed, s->run[r].case_path, tg_case_hash(&c));
                else
                    rec[0] = '\0';
                size_t l = strlen(rec);
                snprintf(rec + l, sizeof rec - l, "commit %s started\n", tg_cli_commit);
                ts = tg_run_create(&c, dir, &run, &err);
            }
            if (ts != TG_OK) {
                fprintf(stderr, "tangle study: %s: %s\n", dir, err.msg);
                rc = ts == TG_EINPUT ? 2 : 1;
                close(lock);
                break;
            }
            if (append_record(dir, rec)) {
                fprintf(stderr, "tangle study: cannot write %s/study.txt: %s\n", dir, strerror(errno));
                tg_run_free(run);
                close(lock);
                rc = 1;
                break;
            }
            fprintf(stderr, "tangle study: [%d/%d] %s: %s\n", n, total, dir,
                    st == RUN_RESUME ? "resuming" : "starting");
            tg_run_set_threads(run, threads);
            tg_run_set_stop_flag(run, &stop_requested);
            cli_attach(run);
            ts = tg_run_execute(run, 0.0, &err);
            if (ts != TG_OK) {
                fprintf(stderr, "tangle study: %s: %s\n", dir, err.msg);
                rc = ts == TG_EHEALTH ? 3 : 1;
            } else if (tg_run_interrupted(run)) {
                fprintf(stderr, "tangle study: interrupted in %s at t = %.4f s; checkpoint written; "
                                "`tangle study %s` carries on\n", dir, tg_sim_time(tg_run_sim(run)), path);
            } else {
                char done[256];
                snprintf(done, sizeof done, "finished with commit %s\n", tg_cli_commit);
                if (append_record(dir, done) || keep_run(s, dir))
                    rc = 1;
            }
            tg_run_free(run);
            close(lock);
        }
    free(s);
    return rc;
}
