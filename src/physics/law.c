/* law.c: the constants of a material pair (SPEC §1.2). */
#include "law.h"

void tg_pairconst_set(tg_pairconst *pc, const tg_material *a, const tg_material *b)
{
    double Ga = a->E / (2.0 * (1.0 + a->nu)), Gb = b->E / (2.0 * (1.0 + b->nu));
    pc->Ystar = 1.0 / ((1.0 - a->nu * a->nu) / a->E + (1.0 - b->nu * b->nu) / b->E);
    pc->Gstar = 1.0 / ((2.0 - a->nu) / Ga + (2.0 - b->nu) / Gb);
    /* Mixed pairs (particle-wall of another material) take the mean of e and
     * of mu: docs/model.md. */
    double e = 0.5 * (a->e + b->e);
    pc->mu = 0.5 * (a->mu + b->mu);
    double le = log(e);
    double beta = le / sqrt(le * le + M_PI * M_PI);
    pc->damp = 2.0 * sqrt(5.0 / 6.0) * fabs(beta);
    pc->t_over_n = sqrt(4.0 * pc->Gstar / pc->Ystar);
}
