/* run_util.h: the tests' own case (spawn_util.h) run in this process. */
#ifndef TG_RUN_UTIL_H
#define TG_RUN_UTIL_H

#include "bed/run.h"
#include "io/checkpoint.h"
#include "io/run_files.h"
#include "step/contact.h"
#include "spawn_util.h"

/* A fresh folder $TMPDIR/NAME_XXXXXX (into dir, n bytes) with the tests'
 * case in it, and the case run on 2 threads to time t: the run, or NULL
 * after printing why. */
static inline tg_run *tg_test_run_to(const char *name, double t, char *dir, size_t n)
{
    char case_path[1200];
    tg_case c;
    tg_error err = {0};
    tg_run *run = NULL;
    char *sets[] = {"run.threads=2"};
    if (tg_make_tmpdir(name, dir, n) || tg_write_test_case(dir, case_path, sizeof case_path)) {
        printf("FAIL cannot set up the work folder\n");
        return NULL;
    }
    if (tg_case_load(case_path, 1, sets, &c, &err) != TG_OK ||
        tg_run_create(&c, NULL, &run, &err) != TG_OK || tg_run_execute(run, t, &err) != TG_OK) {
        printf("FAIL running the tests' case to t = %g s: %s\n", t, err.msg);
        tg_run_free(run);
        return NULL;
    }
    return run;
}

#endif
