/* run_state.h: what a run of the protocol holds, which the protocol
 * (run.c), insertion, the bed's measures and the files of io/ share. */
#ifndef TG_RUN_STATE_H
#define TG_RUN_STATE_H

#include "entangle.h"
#include "step/sim.h"
#include <signal.h>
#include <stdio.h>

#define TG_SETTLE_REST "at rest"
#define TG_SETTLE_TIMEOUT "settle.max_time reached, not at rest"

/* Per-cluster record, indexed by body id (ids are 0, 1, 2 ... in insertion
 * order). */
typedef struct tg_cluster_rec {
    int shape;          /* index into the case's shapes */
    double mass;
    double settled[3];  /* COM when the outlet opened */
    int layer;          /* settled layer, -1 if none */
    double exit_time;   /* s since opening when its COM crossed the outlet plane; -1 */
} tg_cluster_rec;

struct tg_run {
    tg_case c;
    tg_sim *sim;
    char outdir[1024];     /* "" when nothing is written */
    int shape_id[TG_MAX_SHAPES];
    int mat_p, mat_w;
    int vessel;            /* wall index of the vessel profile (shutter first) */
    double R, r_out, z_cone, z_top; /* geometry, z = 0 at the outlet plane */
    double tan_cone;
    double bound;          /* largest bounding radius of the shapes */
    uint64_t rng[4];       /* xoshiro256** */
    tg_phase phase;

    tg_cluster_rec *cl;    /* count entries */
    int inserted, removed, discharged;
    double inserted_mass, removed_mass, discharged_mass;
    double next_batch;     /* time of the next insertion batch */
    double rest_since;     /* start of the current all-at-rest stretch, -1 */
    double t_fill_end, t_open, t_last_exit;
    int arched;
    const char *end_reason;
    const char *settle_end; /* why settling ended: "", TG_SETTLE_REST or TG_SETTLE_TIMEOUT */
    double max_overlap_fill;
    double bed_height, packing_fraction;
    int settled_count;

    /* time series */
    FILE *ts;
    double next_output;
    int last_discharged;
    double last_discharged_mass, last_output_time;
    long sphere_steps;     /* sum over steps of the spheres present */
    double wall_start, wall_time;
    /* wall_time, step and sphere_steps when this process took the run over
     * (zero, or what a checkpoint held): the profile timers (sim->prof,
     * output_time) start at zero in every process, so the profile covers
     * the run from here (tg_run_print_profile) */
    double prof_wall0;
    long prof_step0, prof_ss0;
    double output_time;    /* wall seconds spent writing outputs */
    double next_progress;  /* wall-clock time of the next progress line */
    tg_log_fn log;         /* what the run has to say goes here (tg_run_set_log) */
    void *log_user;
    double log_every;      /* s of wall time between progress lines; <= 0: the case's */

    /* checkpoints and snapshots */
    double next_checkpoint;
    double next_snapshot;
    int snapshots;         /* snapshots written so far */
    long ts_offset;        /* bytes of timeseries.csv at the last checkpoint */
    int resumed;           /* opened from a checkpoint: cut the time series back */
    int interrupted;       /* stopped by the stop flag, checkpoint written */
    volatile sig_atomic_t *stop;

    /* entanglement (entangle.h), as of step ent_step: the present bodies
     * in index order are the measured clusters c, ent_body[c] their bodies */
    tg_ent_shape ent_shape[TG_MAX_SHAPES];
    tg_ent_work ent_work;
    int *ent_count;        /* per measured cluster */
    int *ent_first, *ent_shape_of;
    double *ent_x;         /* 3 per sphere, bodies in index order */
    int *ent_body;         /* body index of each measured cluster */
    int *ent_res;          /* 1 if it is above the outlet plane */
    int ent_n;             /* clusters measured */
    size_t ent_cap, ent_xcap;
    long ent_step;         /* step of the counts, -1: none */
    double ent_time;       /* wall seconds spent measuring */
    int *ent_settled;      /* per cluster id: its count when the outlet opened, -1 */
    int just_opened;       /* the outlet opened in this step: snapshot it */
    void *ev;              /* a step's exits and removals (run.c), ev_cap bytes' worth */
    size_t ev_cap;
};

#endif
