/* bed.h: measures of the settled bed (bed.c). */
#ifndef TG_BED_H
#define TG_BED_H

#include "run_state.h"

double tg_bed_height(const tg_run *run);
double tg_bed_packing(const tg_run *run, double height);
/* Entanglement counts of the present bodies (run->ent_count) as of this
 * step, computed once per step; their figures in out (NULL: not wanted). */
tg_status tg_bed_entangle(tg_run *run, tg_entangle_stats *out, tg_error *err);

#endif
