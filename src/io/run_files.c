/* run_files.c: a run with its files. tg_run_execute steps the protocol
 * (bed/run.c) and writes, at their intervals, the time series and the
 * summary (output.c), the snapshots (snapshot.c) and the checkpoints
 * (checkpoint.c); tg_run_load and tg_run_resume build a run of the case a
 * checkpoint holds and fill it from the file. */
#include "run_files.h"
#include "checkpoint.h"
#include "output.h"
#include "snapshot.h"
#include "core/loop.h"
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

tg_status tg_run_load(const char *path, const char *outdir, tg_run **out, tg_error *err)
{
    *out = NULL;
    tg_ckpt *ck;
    tg_status st = tg_checkpoint_open(path, &ck, err);
    if (st != TG_OK)
        return st;
    tg_run *run;
    if ((st = tg_run_create(tg_checkpoint_case(ck), outdir, &run, err)) == TG_OK &&
        (st = tg_checkpoint_load(ck, run, err)) != TG_OK) {
        tg_run_free(run);
        run = NULL;
    }
    tg_checkpoint_close(ck);
    *out = st == TG_OK ? run : NULL;
    return st;
}

tg_status tg_run_resume(const char *outdir, tg_run **out, tg_error *err)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/checkpoint.bin", outdir);
    tg_status st = tg_run_load(path, outdir, out, err);
    if (st != TG_OK)
        return st;
    /* the rows before the checkpoint must all be there: never pad the time
     * series with zeros up to the recorded length */
    snprintf(path, sizeof path, "%s/timeseries.csv", outdir);
    struct stat sts;
    long have = stat(path, &sts) == 0 ? (long)sts.st_size : -1;
    if (have < (*out)->ts_offset) {
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg,
                 "%s is shorter than checkpoint.bin expects (%ld < %ld bytes): rows before the "
                 "checkpoint were lost (a power cut?); the run cannot be resumed",
                 path, have, (*out)->ts_offset);
        tg_run_free(*out);
        *out = NULL;
        return TG_EINPUT;
    }
    (*out)->resumed = 1;
    return st;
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

tg_status tg_run_execute(tg_run *run, double t_stop, tg_error *err)
{
    tg_status st = TG_OK;
    tg_sim *sim = run->sim;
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
        int stop = run->stop && *run->stop;
        if (due)
            run->next_checkpoint += run->c.checkpoint_interval;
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
            if ((st = tg_output_row(run, err)) != TG_OK)
                break;
            run->next_output += run->c.output_interval;
        }
        /* snapshots at their interval, and always the settled bed */
        int snap = run->c.snapshot_interval > 0.0 && sim->t >= run->next_snapshot - 0.5 * run->c.dt;
        if (snap)
            run->next_snapshot += run->c.snapshot_interval;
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
    if (st == TG_OK && run->phase == TG_PHASE_DONE)
        st = tg_output_row(run, err);
    if (st == TG_OK && run->phase == TG_PHASE_DONE) {
        if (run->outdir[0])
            st = tg_output_final(run, err);
    }
    return st;
}
