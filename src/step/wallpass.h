/* wallpass.h: the wall contacts of the spheres near a wall (wallpass.c),
 * a pass of the step before the pair pass: each sphere writes one wall
 * record, which its body adds after its pair records in the force pass
 * (tg_spheres_force). The geometry of the walls is space/wall.c's; the
 * force law, in lanes, pairs.h's. */
#ifndef TG_WALLPASS_H
#define TG_WALLPASS_H

#include "state.h"

/* The wall contacts of the near-wall spheres nlist[q0 .. q1): each writes
 * its one wall record (S->wrec), the force and torque of its contacts
 * summed in slot order, and carries its springs over; *maxov rises to the
 * largest overlap over radius. Returns the number of contacts. */
int tg_wallpass_range(tg_sim *sim, int q0, int q1, double *maxov);
/* All of them, in even shares of the threads: the number of contacts, and
 * in *maxov the largest overlap over radius. */
int tg_wallpass(tg_sim *sim, double *maxov);

#endif
