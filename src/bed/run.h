/* run.h: a run of the paper's protocol (fill -> settle -> discharge) on top
 * of the engine, step by step (run.c). Internal to the library. */
#ifndef TG_RUN_H
#define TG_RUN_H

#include "run_state.h"

/* Hands a line to the run's receiver, if it has one. */
void tg_run_log(const tg_run *run, tg_log_kind kind, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The protocol, step by step (io/run_files.c drives it): the phase's
 * business before a step (an insertion batch, the settle test, the outlet
 * opened), then the step with its accounting (clusters gone, discharged)
 * and the health guard. */
tg_status tg_run_advance_phase(tg_run *run, tg_error *err);
tg_status tg_run_step(tg_run *run, tg_error *err);

/* The largest cluster speed, |v| + |omega| r_bound (the settle test's). */
double tg_run_max_speed(const tg_run *run);

#endif
