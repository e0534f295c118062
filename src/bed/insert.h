/* insert.h: the random numbers of insertion (insert.c). */
#ifndef TG_INSERT_H
#define TG_INSERT_H

#include <stdint.h>

double tg_rng_uniform(uint64_t s[4]);
void tg_rng_seed(uint64_t s[4], uint64_t seed);

#endif
