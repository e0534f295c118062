/* body.h: the integrator of the rigid clusters and the upkeep of their
 * arrays (body.c). */
#ifndef TG_BODY_H
#define TG_BODY_H

#include "tangle.h"
#include "bodies.h"
#include "core/vec.h"
#include <stdint.h>

typedef struct tg_recmap tg_recmap;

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

/* first half of a step: kick by dt/2, drift by dt, place the spheres;
 * returns 1 if a sphere moved more than skin/2 since the last rebuild */
int tg_body_advance(tg_sim *sim, double dt);
void tg_body_place_spheres(tg_sim *sim);
/* sum the sphere forces onto the bodies list[0..n), their pair records
 * where m says (tg_recmap), then (h > 0) kick them by h; returns the lowest
 * body index with a non-finite state after the kick, or sim->b.n if none */
int tg_body_finish_list(tg_sim *sim, const int32_t *list, int n, double h, const tg_recmap *m);
tg_vec3 tg_body_omega(const tg_sim *sim, int b);
int tg_body_reserve(tg_bodies *b, int n);
int tg_spheres_reserve(tg_spheres *s, int n);
int tg_body_compact(tg_sim *sim, int32_t *bmap);
void tg_body_derive(tg_bodies *B, int b); /* inv_mass, inv_inertia from mass, inertia */
int tg_body_map_spheres(tg_sim *sim);
void tg_body_reorder(tg_sim *sim, int32_t *bmap, int32_t *perm, void *scratch);

#endif
