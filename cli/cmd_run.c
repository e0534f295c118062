/* tangle run, tangle keys: run or check a case; list the case keys. */
#include "cli.h"
#include "rundir.h"
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <string.h>

/* The one piece of process-wide state: set by SIGINT/SIGTERM, read by the
 * run loop, which then writes a checkpoint and stops. */
static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

/* Before the run is opened: a signal while the case or the checkpoint is
 * read then stops the run at its first step, cleanly, instead of killing the
 * process half-way through opening it. */
static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* Runs to the end or to an interrupt (or stop_at > 0: to that time, where
 * it writes a checkpoint as an interrupt does); the exit status of
 * docs/restart.md. On ranks, rank 0 speaks. */
static int execute(tg_run *run, const char *outdir, int profile, double stop_at)
{
    tg_run_set_stop_flag(run, &stop_requested);
    cli_attach(run);
    if (!cli_speaks())
        tg_run_set_log(run, NULL, NULL, 0.0);
    tg_error err = {0};
    tg_status st = tg_run_execute(run, stop_at, &err);
    if (st == TG_OK && stop_at > 0.0 && tg_run_phase(run) != TG_PHASE_DONE &&
        !tg_run_interrupted(run)) {
        stop_requested = 1;
        st = tg_run_execute(run, 0.0, &err);
    }
    int rc = 0;
    const int rank = tg_comm_rank(cli_comm());
    if (st != TG_OK) {
        if (tg_comm_size(cli_comm()) > 1)
            fprintf(stderr, "tangle (rank %d): %s\n", rank, err.msg);
        else
            fprintf(stderr, "tangle: %s\n", err.msg);
        rc = st == TG_EINPUT ? 2 : (st == TG_EHEALTH ? 3 : 1);
    } else if (!cli_speaks()) {
    } else if (tg_run_interrupted(run)) {
        fprintf(stderr, "\ntangle: %s at t = %.4f s; checkpoint written; continue with: tangle resume %s\n",
                stop_at > 0.0 ? "stopped" : "interrupted", tg_sim_time(tg_run_sim(run)), outdir);
    } else {
        fprintf(stderr, "tangle: results in %s (summary.txt, timeseries.csv, clusters.csv)\n", outdir);
    }
    if (profile && cli_speaks())
        tg_run_print_profile(run, stderr);
    tg_run_free(run);
    return rc;
}

static int usage_run(void)
{
    fprintf(stderr, "usage: tangle run CASE.ini [-o DIR] [--set section.key=value]... [--check] [--overwrite]\n"
                    "                [--stop-at T] [--profile]\n"
                    "  CASE.ini:    a case file, or 'quick' for the embedded default case\n"
                    "  -o DIR:      output folder (default out/NAME); one holding a run is refused\n"
                    "  --overwrite: replace the run in DIR (its files only: docs/restart.md)\n"
                    "  --check:     validate the case only, write nothing\n"
                    "  --stop-at T: stop at simulated time T s with a checkpoint, as an interrupt does\n"
                    "  --profile:   print where the time went\n"
                    "  under mpirun (the MPI build): the run on its ranks, the same bits\n");
    return 2;
}

int cmd_run(int argc, char **argv)
{
    const char *path = NULL, *outdir = NULL, *sv = NULL;
    int check = 0, nset = 0, profile = 0, overwrite = 0, bad = 0;
    double stop_at = 0.0;
    if (argc == 0)
        return usage_run();
    char **sets = calloc((size_t)argc + 1, sizeof *sets);
    if (!sets) {
        fprintf(stderr, "tangle: out of memory\n");
        return 1;
    }
    for (int i = 0; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "-o")) {
            bad = !cli_value("run", argc, argv, &i, "the output folder", &outdir);
        } else if (!strcmp(argv[i], "--set")) {
            bad = !(sets[nset] = (char *)cli_value("run", argc, argv, &i, "section.key=value", NULL));
            nset++;
        } else if (!strcmp(argv[i], "--check")) {
            check = 1;
        } else if (!strcmp(argv[i], "--stop-at")) {
            const char *v = cli_value("run", argc, argv, &i, "a time in s", &sv);
            bad = !v || cli_parse_double("--stop-at", v, &stop_at);
            if (!bad && stop_at <= 0.0) {
                fprintf(stderr, "tangle run: --stop-at takes a time > 0 s (got %s)\n", v);
                bad = 1;
            }
        } else if (!strcmp(argv[i], "--profile")) {
            profile = 1;
        } else if (!strcmp(argv[i], "--overwrite")) {
            overwrite = 1;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle run: unknown option %s (options: -o, --set, --check, --overwrite, --stop-at, --profile)\n",
                    argv[i]);
            bad = 1;
        } else if (path) {
            fprintf(stderr, "tangle run: one case at a time (got %s and %s)\n", path, argv[i]);
            bad = 1;
        } else {
            path = argv[i];
        }
    }
    if (!bad && !path) {
        fprintf(stderr, "tangle run: no case file given (a file, or 'quick')\n");
        bad = 1;
    }
    if (bad) {
        free(sets);
        return 2;
    }
    tg_case c;
    tg_error err = {0};
    tg_status st = tg_case_load(strcmp(path, "quick") ? path : NULL, nset, sets, &c, &err);
    free(sets);
    if (st != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 2;
    }
    if (check) {
        printf("%s: ok (%d clusters of %d shape%s, %.3g s)\n", c.path, c.count, c.nshapes,
               c.nshapes > 1 ? "s" : "", c.end_time);
        return 0;
    }
    char def[1200];
    if (!outdir) {
        snprintf(def, sizeof def, "out/%s", c.name);
        outdir = def;
    }
    /* before anything is written: never over another run unasked (rank 0
     * alone writes) */
    if (cli_speaks() && (st = tg_rundir_prepare(outdir, overwrite, &err)) != TG_OK)
        fprintf(stderr, "tangle: %s\n", err.msg);
    if (cli_agree(st != TG_OK))
        return st == TG_EINPUT || st == TG_OK ? 2 : 1;
    tg_run *run = NULL;
    catch_signals();
    st = tg_run_create(&c, cli_speaks() ? outdir : NULL, &run, &err);
    if (st == TG_OK && (st = tg_run_use_ranks(run, cli_comm(), &err)) != TG_OK) {
        tg_run_free(run);
        run = NULL;
    }
    if (st != TG_OK)
        fprintf(stderr, "tangle: %s\n", err.msg);
    if (cli_agree(st != TG_OK)) {
        tg_run_free(run);
        return st == TG_EINPUT || st == TG_OK ? 2 : 1;
    }
    return execute(run, outdir, profile, stop_at);
}

int cmd_resume(int argc, char **argv)
{
    const char *dir = NULL;
    const char *tv = NULL, *sv = NULL;
    int threads = -1, profile = 0;
    double stop_at = 0.0;
    if (argc == 0) {
        fprintf(stderr, "usage: tangle resume RUN_DIR [--threads N] [--stop-at T] [--profile]\n");
        return 2;
    }
    for (int i = 0; i < argc; i++) {
        const char *v;
        if (!strcmp(argv[i], "--threads")) {
            if (!(v = cli_value("resume", argc, argv, &i, "a thread count", &tv)) ||
                cli_parse_int("--threads", v, 0, 1024, &threads))
                return 2;
        } else if (!strcmp(argv[i], "--stop-at")) {
            if (!(v = cli_value("resume", argc, argv, &i, "a time in s", &sv)) ||
                cli_parse_double("--stop-at", v, &stop_at))
                return 2;
            if (stop_at <= 0.0) {
                fprintf(stderr, "tangle resume: --stop-at takes a time > 0 s (got %s)\n", v);
                return 2;
            }
        } else if (!strcmp(argv[i], "--profile")) {
            profile = 1;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "tangle resume: unknown option %s (options: --threads, --stop-at, --profile)\n", argv[i]);
            return 2;
        } else if (dir) {
            fprintf(stderr, "tangle resume: one run folder at a time (got %s and %s)\n", dir, argv[i]);
            return 2;
        } else {
            dir = argv[i];
        }
    }
    if (!dir) {
        fprintf(stderr, "tangle resume: no run folder given\n");
        return 2;
    }
    tg_rundir r;
    tg_error err = {0};
    tg_status st = tg_rundir_inspect(dir, &r, &err);
    if (st != TG_OK)
        fprintf(stderr, "tangle: %s\n", err.msg);
    if (cli_agree(st != TG_OK))
        return 2;
    if (r.state == TG_RUNDIR_FINISHED) {
        /* resuming would only redo its end from the last checkpoint */
        if (cli_speaks())
            fprintf(stderr, "tangle: %s holds a finished run%s%s (%s): nothing to resume\n", dir,
                    r.name[0] ? " of " : "", r.name, r.files);
        return 0;
    }
    tg_run *run;
    catch_signals();
    st = tg_run_resume_ranks(dir, cli_comm(), &run, &err);
    if (st != TG_OK) {
        fprintf(stderr, "tangle: %s\n", err.msg);
        return 2;
    }
    if (threads >= 0)
        tg_run_set_threads(run, threads);
    return execute(run, dir, profile, stop_at);
}


int cmd_keys(int argc, char **argv)
{
    if (argc > 0) {
        fprintf(stderr, "tangle keys: takes no arguments (got %s)\n", argv[0]);
        return 2;
    }
    tg_case_print_keys(stdout);
    return 0;
}
