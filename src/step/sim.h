/* sim.h: the step of the simulation (sim.c) and the views of the
 * simulation object (state.h) that the lower layers work on. */
#ifndef TG_SIM_H
#define TG_SIM_H

#include "state.h"

/* The integrator's view of the simulation (physics/body.h). */
static inline tg_rigid tg_sim_rigid(tg_sim *sim)
{
    return (tg_rigid){&sim->b, &sim->s, sim->shapes};
}

/* How the integrator steps the bodies: each thread those of its range of
 * the force pass. */
static inline tg_body_par tg_sim_body_par(const tg_sim *sim)
{
    const tg_sched *K = &sim->sched;
    return (tg_body_par){sim->par.gravity, sim->par.skin, sim->simd, sim->lanes, sim->tau,
                         K->bcut, K->nt, K->nb};
}

/* A neighbour rebuild: the list in cell order with its histories carried
 * over (space/grid.c), the spheres near a wall with theirs (space/wall.c),
 * then the force pass's schedule for the new list (contact.c). -1: out of
 * memory. */
int tg_sim_rebuild(tg_sim *sim);

#endif
