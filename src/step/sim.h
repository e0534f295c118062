/* sim.h: the step of the simulation (sim.c). */
#ifndef TG_SIM_H
#define TG_SIM_H

#include "state.h"

/* A neighbour rebuild: the list in cell order with its histories carried
 * over (space/grid.c), the spheres near a wall with theirs (space/wall.c),
 * then the force pass's schedule for the new list (contact.c). -1: out of
 * memory. */
int tg_sim_rebuild(tg_sim *sim);
/* On MPI ranks (step/ranks.h): tg_ranks_use and tg_ranks_gather, each
 * with the force pass's schedule made again where the list was kept or
 * moved. -1: out of memory. */
int tg_sim_use_ranks(tg_sim *sim, tg_comm *comm);
int tg_sim_gather(tg_sim *sim);

#endif
