/* study.h: a study file (docs/study-files.md) read for tangle study and
 * tangle gather. */
#ifndef TG_CLI_STUDY_H
#define TG_CLI_STUDY_H
#include "tangle.h"

#define STUDY_MAX_RUNS 256
#define STUDY_MAX_SETS 64
#define STUDY_MAX_SEEDS 32

typedef struct study_run {
    char name[128];
    char case_path[1024];
    int line;                        /* of its [section] header */
    long seed[STUDY_MAX_SEEDS];
    int nseeds;
    char set[STUDY_MAX_SETS][512];   /* section.key=value, after [all]'s */
    int nsets;
} study_run;

typedef struct study {
    char path[1024];
    char name[128];
    char runs_dir[1024];             /* where the run folders go */
    char results_dir[1024];          /* where tangle gather writes */
    int threads;
    double window_start;             /* s after opening where the steady window starts */
    char set[STUDY_MAX_SETS][512];   /* [all]: for every run */
    int nsets;
    study_run run[STUDY_MAX_RUNS];
    int nruns;
} study;

/* Reads and checks a study file: every run's case loads with its
 * overrides. 0, or -1 after printing one line that names the file and line. */
int study_load(const char *path, study *s);
/* The effective case of run r with seed k, and its folder. 0, or -1 after
 * printing why. */
int study_case(const study *s, int r, int k, tg_case *c, char *dir, size_t dirlen);

#endif
