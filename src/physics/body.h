/* body.h: the integrator of the rigid clusters and the upkeep of their
 * arrays (body.c). */
#ifndef TG_BODY_H
#define TG_BODY_H

#include "tangle.h"
#include "bodies.h"
#include "core/vec.h"
#include <stdint.h>

/* What the integrator works on: the bodies, their spheres and the shapes
 * the bodies are made of. */
typedef struct tg_rigid {
    tg_bodies *b;
    tg_spheres *s;
    tg_shape *const *shapes;
} tg_rigid;

/* How the integrator steps them. */
typedef struct tg_body_par {
    const double *gravity; /* 3 components, m/s^2 */
    double skin;       /* of the neighbour list: half of it moved asks for a rebuild */
    int simd;          /* the lanes' instruction set (core/loop.h) */
    int lanes;         /* 1: the first half step in vector lanes (advance.h) */
    int tau;           /* 1: every body is one sphere at its centre */
    /* the bodies each thread steps: [bcut[u], bcut[u + 1]) of thread u
     * where the team has nt threads and no body was added past nb (the
     * force pass's ranges, so that a thread steps the bodies it summed);
     * else even shares (bcut NULL: always) */
    const int32_t *bcut;
    int nt, nb;
} tg_body_par;

/* Where sphere k of shape sh lies from the centre of its body, in the world
 * frame, for a body turned by m: the one place that puts a body's spheres
 * (the integrator, a body added, an insertion's trial position). */
static inline __attribute__((always_inline)) tg_vec3 tg_body_sphere_offset(const tg_shape *sh,
                                                                          tg_mat3 m, int k)
{
    return mat3_mul(m, v3(sh->pos[3 * k], sh->pos[3 * k + 1], sh->pos[3 * k + 2]));
}

/* The packed values of a sphere at offset r from its body's centre X, for
 * a body moving at V and spinning at w. */
static inline __attribute__((always_inline)) tg_sphkin tg_body_sphere_kin(tg_vec3 X, tg_vec3 V,
                                                                         tg_vec3 w, tg_vec3 r)
{
    const tg_vec3 v = v3_add(V, v3_cross(w, r));
    return (tg_sphkin){X.x + r.x, X.y + r.y, X.z + r.z, v.x, v.y, v.z, w.x, w.y, w.z};
}

/* The first half of a step: kick by dt/2, drift by dt, place the spheres;
 * returns 1 if a sphere moved more than skin/2 since the last rebuild.
 * *scalar counts the bodies the lanes left to the scalar way. */
int tg_body_advance(const tg_rigid *r, const tg_body_par *p, double dt, long *scalar);
/* The second half: every body kicked by h with the force and torque summed
 * onto it (force, torque) and gravity. Returns the lowest body index whose
 * state is not finite after the kick, or B->n if none. */
int tg_body_kick(tg_bodies *B, const tg_body_par *p, double h);
void tg_body_place_spheres(const tg_rigid *r);
void tg_body_place_list(const tg_rigid *r, const int32_t *list, int n); /* those bodies' only */
tg_vec3 tg_body_omega(const tg_bodies *B, int b);
int tg_body_reserve(tg_bodies *b, int n);
int tg_spheres_reserve(tg_spheres *s, int n);
int tg_body_compact(tg_bodies *B, tg_spheres *S, int32_t *bmap);
void tg_body_derive(tg_bodies *B, int b); /* inv_mass, inv_inertia from mass, inertia */
int tg_body_map_spheres(const tg_rigid *r);
/* The same for the last body alone, whose spheres are s0, s0 + 1, ..: the
 * others' map is kept (a body added). -1: out of memory. */
int tg_body_map_last(const tg_rigid *r, int s0);
void tg_body_reorder(tg_bodies *B, tg_spheres *S, int32_t *bmap, int32_t *perm, void *scratch);

#endif
