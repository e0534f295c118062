/* run_files.c: a run with its files. tg_run_execute steps the protocol
 * (bed/run.c) and writes, at their intervals, the time series and the
 * summary (output.c), the snapshots (snapshot.c) and the checkpoints
 * (checkpoint.c); tg_run_load and tg_run_resume build a run of the case a
 * checkpoint holds and fill it from the file. */
#include "run_files.h"
#include "checkpoint.h"
#include "output.h"
#include "snapshot.h"
#include "core/comm.h"
#include "core/loop.h"
#include "step/ranks.h"
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

/* 1 on every rank if st failed on any (a rank that fails alone must not
 * leave the others waiting in the step's exchanges). */
static int failed_anywhere(tg_comm *comm, tg_status st)
{
    int64_t bad = st != TG_OK;
    tg_comm_max_long(comm, &bad, 1);
    return bad != 0;
}

static tg_status elsewhere(tg_status st, tg_error *err)
{
    if (st == TG_OK)
        st = tg_error_set(err, TG_EINPUT, "another rank could not open the run (its message "
                                          "is on its standard error)");
    return st;
}

tg_status tg_run_use_ranks(tg_run *run, tg_comm *comm, tg_error *err)
{
    if (!comm)
        return TG_OK;
    return tg_sim_use_ranks(run->sim, comm) ? tg_error_set(err, TG_ENOMEM, "out of memory "
                                                                     "spreading the run over "
                                                                     "the ranks")
                                        : TG_OK;
}

/* The run of the checkpoint at path, on the ranks of comm (NULL: one
 * process): rank 0 reads the bed, and writes into outdir. */
static tg_status load_on(const char *path, const char *outdir, tg_comm *comm, tg_run **out,
                         tg_error *err)
{
    *out = NULL;
    const int me = tg_comm_rank(comm);
    tg_ckpt *ck = NULL;
    tg_run *run = NULL;
    tg_status st = tg_checkpoint_open(path, &ck, err);
    if (st == TG_OK)
        st = tg_run_create(tg_checkpoint_case(ck), me == 0 ? outdir : NULL, &run, err);
    if (failed_anywhere(comm, st)) {
        tg_run_free(run);
        tg_checkpoint_close(ck);
        return elsewhere(st, err);
    }
    st = me == 0 ? tg_checkpoint_load(ck, run, err) : tg_checkpoint_load_run(ck, run, err);
    tg_checkpoint_close(ck);
    if (failed_anywhere(comm, st) || (st = tg_run_use_ranks(run, comm, err)) != TG_OK) {
        tg_run_free(run);
        return elsewhere(st, err);
    }
    *out = run;
    return TG_OK;
}

tg_status tg_run_load(const char *path, const char *outdir, tg_run **out, tg_error *err)
{
    return load_on(path, outdir, NULL, out, err);
}

tg_status tg_run_resume_ranks(const char *outdir, tg_comm *comm, tg_run **out, tg_error *err)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/checkpoint.bin", outdir);
    tg_status st = load_on(path, outdir, comm, out, err);
    if (st != TG_OK)
        return st;
    /* the rows before the checkpoint must all be there: never pad the time
     * series with zeros up to the recorded length */
    snprintf(path, sizeof path, "%s/timeseries.csv", outdir);
    struct stat sts;
    long have = stat(path, &sts) == 0 ? (long)sts.st_size : -1;
    if (tg_comm_rank(comm) == 0 && have < (*out)->ts_offset) {
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg,
                 "%s is shorter than checkpoint.bin expects (%ld < %ld bytes): rows before the "
                 "checkpoint were lost (a power cut?); the run cannot be resumed",
                 path, have, (*out)->ts_offset);
        st = TG_EINPUT;
    }
    if (failed_anywhere(comm, st)) {
        tg_run_free(*out);
        *out = NULL;
        return elsewhere(st, err);
    }
    (*out)->resumed = 1;
    return st;
}

tg_status tg_run_resume(const char *outdir, tg_run **out, tg_error *err)
{
    return tg_run_resume_ranks(outdir, NULL, out, err);
}

static tg_status write_checkpoint(tg_run *run, tg_error *err)
{
    if (run->ts) {
        fflush(run->ts);
        fsync(fileno(run->ts)); /* the rows the checkpoint counts are on disk */
        run->ts_offset = ftell(run->ts);
    }
    char path[2048];
    snprintf(path, sizeof path, "%s/checkpoint.bin", run->outdir);
    return tg_checkpoint_write(run, path, err);
}

/* On ranks, the whole bed to rank 0 for what reads it all (rows,
 * snapshots, checkpoints): every rank calls this at the same steps (the
 * protocol's state is the same on all). Nothing in one process. */
static tg_status whole_bed(tg_run *run, tg_error *err)
{
    return tg_sim_gather(run->sim) ? tg_error_set(err, TG_ENOMEM, "out of memory gathering "
                                                                   "the bed to rank 0")
                                     : TG_OK;
}

tg_status tg_run_execute(tg_run *run, double t_stop, tg_error *err)
{
    tg_status st = TG_OK;
    tg_sim *sim = run->sim;
    tg_comm *comm = tg_ranks_comm(sim);
    if (run->outdir[0] && !run->ts) {
        if ((st = tg_output_open(run, err)) != TG_OK)
            return st;
        if (!run->resumed && (st = tg_snapshot_walls(run, err)) != TG_OK)
            return st;
    }
    double w0 = tg_now();
    run->wall_start = w0;
    run->interrupted = 0;
    while (run->phase != TG_PHASE_DONE) {
        if (t_stop > 0.0 && sim->t >= t_stop - 0.5 * run->c.dt)
            break;
        /* Checkpoints are taken here, at the top of the loop, so that a
         * resumed run re-enters the loop exactly where this one is. */
        int due = run->c.checkpoint_interval > 0.0 &&
                  sim->t >= run->next_checkpoint - 0.5 * run->c.dt;
        int64_t stop = run->stop && *run->stop; /* on ranks: a stop on any stops all */
        tg_comm_max_long(comm, &stop, 1);
        if (due)
            run->next_checkpoint += run->c.checkpoint_interval;
        if ((due || stop) && (st = whole_bed(run, err)) != TG_OK)
            break;
        if ((due || stop) && run->outdir[0]) {
            run->wall_time += tg_now() - w0;
            w0 = tg_now();
            if ((st = write_checkpoint(run, err)) != TG_OK)
                break;
        }
        if (stop) {
            run->interrupted = 1;
            break;
        }
        if ((st = tg_run_advance_phase(run, err)) != TG_OK || run->phase == TG_PHASE_DONE)
            break;
        double to = tg_now(), e0 = run->ent_time;
        if (sim->t >= run->next_output - 0.5 * run->c.dt) {
            if ((st = whole_bed(run, err)) != TG_OK || (st = tg_output_row(run, err)) != TG_OK)
                break;
            run->next_output += run->c.output_interval;
        }
        /* snapshots at their interval, and always the settled bed */
        int snap = run->c.snapshot_interval > 0.0 && sim->t >= run->next_snapshot - 0.5 * run->c.dt;
        if (snap)
            run->next_snapshot += run->c.snapshot_interval;
        if ((snap || run->just_opened) && (st = whole_bed(run, err)) != TG_OK)
            break;
        if ((snap || run->just_opened) && run->outdir[0] &&
            (st = tg_snapshot_write(run, err)) != TG_OK)
            break;
        run->just_opened = 0;
        run->output_time += tg_now() - to - (run->ent_time - e0);
        if ((st = tg_run_step(run, err)) != TG_OK)
            break;
    }
    run->wall_time += tg_now() - w0;
    run->wall_start = 0.0;
    if (st == TG_OK && run->phase == TG_PHASE_DONE && (st = whole_bed(run, err)) == TG_OK)
        st = tg_output_row(run, err);
    if (st == TG_OK && run->phase == TG_PHASE_DONE) {
        if (run->outdir[0])
            st = tg_output_final(run, err);
    }
    return st;
}
