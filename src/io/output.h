/* output.h: the time series and the summary of a run (output.c). */
#ifndef TG_OUTPUT_H
#define TG_OUTPUT_H

#include "bed/run.h"

tg_status tg_output_open(tg_run *run, tg_error *err);
tg_status tg_output_row(tg_run *run, tg_error *err);
tg_status tg_output_final(tg_run *run, tg_error *err);
void tg_output_close(tg_run *run);

#endif
