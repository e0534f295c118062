/* checkpoint.h: a run's whole state in one file, to carry on from (checkpoint.c). */
#ifndef TG_CHECKPOINT_H
#define TG_CHECKPOINT_H

#include "bed/run.h"
#include <stdint.h>

tg_status tg_checkpoint_write(tg_run *run, const char *path, tg_error *err);
tg_status tg_checkpoint_read(const char *path, const char *outdir, tg_run **out, tg_error *err);
#define TG_CKPT_VERSION 5u /* checkpoint.c writes version 5; reads 1 to 5 */
/* the format version of a checkpoint file, or 0 if it is not one */
uint32_t tg_checkpoint_version(const char *path);

#endif
