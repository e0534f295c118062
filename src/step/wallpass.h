/* wallpass.h: the force pass's wall contacts (wallpass.c). The force pass
 * (contact.c) computes those of each block's near-wall spheres right after
 * the block's pairs, while the spheres are in the cache; each sphere writes
 * one wall record, which its body adds after its pair records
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

#endif
