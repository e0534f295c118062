/* run_files.h: a run with its files (run_files.c). */
#ifndef TG_RUN_FILES_H
#define TG_RUN_FILES_H

#include "bed/run.h"

/* The run that the checkpoint at path holds, writing into outdir (NULL:
 * nothing written); tg_run_resume is this for outdir/checkpoint.bin, with
 * the time series checked. */
tg_status tg_run_load(const char *path, const char *outdir, tg_run **out, tg_error *err);

#endif
