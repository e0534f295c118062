/* rundir.h: what an output folder holds of a run, and readying one for a
 * new run (docs/restart.md, "The output folder"). Internal to the library. */
#ifndef TG_RUNDIR_H
#define TG_RUNDIR_H

#include "tangle.h"

typedef enum {
    TG_RUNDIR_FREE,      /* absent, or holds none of the files a run writes */
    TG_RUNDIR_STARTED,   /* a run's files, but no checkpoint and no results */
    TG_RUNDIR_RESUMABLE, /* checkpoint.bin, not finished: tangle resume */
    TG_RUNDIR_FINISHED,  /* summary.txt and clusters.csv */
} tg_rundir_state;

typedef struct {
    tg_rundir_state state;
    int exists;
    char name[128];   /* the run's name, from summary.txt; "" if none */
    char files[600];  /* the run's files found: "summary.txt, clusters.csv, ..." */
} tg_rundir;

/* What dir holds. TG_EINPUT if dir cannot be an output folder: it is not
 * a folder, it cannot be looked at, or its name is too long. */
tg_status tg_rundir_inspect(const char *dir, tg_rundir *out, tg_error *err);

/* Readies dir for a new run, before anything is written: refuses
 * (TG_EINPUT, saying what dir holds and what to do) a folder that holds a
 * run, unless overwrite, which removes that run's files, and only those;
 * then creates dir if need be (TG_EINPUT if it cannot be created or
 * written in). A folder without a run's files is used as it is. */
tg_status tg_rundir_prepare(const char *dir, int overwrite, tg_error *err);

#endif
