/* checkpoint.h: a run's whole state in one file, to carry on from (checkpoint.c). */
#ifndef TG_CHECKPOINT_H
#define TG_CHECKPOINT_H

#include "bed/run.h"
#include <stdint.h>

tg_status tg_checkpoint_write(tg_run *run, const char *path, tg_error *err);
/* Reading is in two steps, so that the run is built by its own code from
 * the case the file holds: tg_checkpoint_open checks the file whole (its
 * checksum, its field table) and reads its case; the caller makes a run of
 * that case (tg_run_create) and tg_checkpoint_load fills it with the state
 * (on failure the caller frees the run). */
typedef struct tg_ckpt tg_ckpt;
tg_status tg_checkpoint_open(const char *path, tg_ckpt **out, tg_error *err);
const tg_case *tg_checkpoint_case(const tg_ckpt *ck);
tg_status tg_checkpoint_load(tg_ckpt *ck, tg_run *run, tg_error *err);
/* The run's state without the bed (its clusters' records, counters, walls,
 * time): for the ranks of a run on MPI ranks other than 0, which reads the
 * bed (ranks.h, tg_ranks_use). */
tg_status tg_checkpoint_load_run(tg_ckpt *ck, tg_run *run, tg_error *err);
void tg_checkpoint_close(tg_ckpt *ck);
#define TG_CKPT_VERSION 5u /* checkpoint.c writes version 5; reads 1 to 5 */
/* the format version of a checkpoint file, or 0 if it is not one */
uint32_t tg_checkpoint_version(const char *path);

#endif
