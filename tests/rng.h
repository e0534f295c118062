/* rng.h: the tests' deterministic random numbers (splitmix64), each test
 * with a state of its own so that its draws do not depend on another's. */
#ifndef TG_TEST_RNG_H
#define TG_TEST_RNG_H
#include <stdint.h>

static inline uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* uniform in [0, 1), 53 bits */
static inline double rng_uniform(uint64_t *state)
{
    return (double)(splitmix64(state) >> 11) * 0x1.0p-53;
}
#endif
