/* hash.h: FNV-1a 64, the one hash of tangle (checkpoint checksums, state
 * hashes, case hashes). */
#ifndef TG_HASH_H
#define TG_HASH_H

#include <stddef.h>
#include <stdint.h>

#define TG_FNV_START 0xcbf29ce484222325ULL

/* h folded with the n bytes at p; start from TG_FNV_START. */
static inline uint64_t tg_fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) {
        h ^= c[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

#endif
