/* shape.h: what the engine needs of a cluster shape beyond tangle.h
 * (shape.c: shapes and their mass properties). */
#ifndef TG_SHAPE_H
#define TG_SHAPE_H

#include "tangle.h"

/* 1 if a body of shape sh is one sphere at its centre of mass (then I1 =
 * I2 = I3, and the sphere's centre is the body's). */
static inline int tg_shape_centred(const tg_shape *sh)
{
    return sh->n == 1 && sh->pos[0] == 0.0 && sh->pos[1] == 0.0 && sh->pos[2] == 0.0;
}
void tg_shape_mass_integrate(int n, const double *c, const double *r, double density, int res,
                             double *vol, double com[3], double I[9]);

#endif
