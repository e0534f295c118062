/* bodies.h: the arrays of the rigid clusters and of their element spheres,
 * which the integrator (body.c), the neighbour list and the force pass
 * share. */
#ifndef TG_BODIES_H
#define TG_BODIES_H

#include "core/vec.h"
#include <stdint.h>

/* What the pair pass reads of a sphere, packed: a partner's nine values
 * lie in two cache lines instead of nine, one per array (the gathers from
 * nine arrays cost most of the pair pass at 400k spheres: docs/performance.md).
 * Written by the bodies (tg_body_advance) every step. */
typedef struct tg_sphkin {
    double x, y, z;    /* centre */
    double vx, vy, vz; /* velocity of the centre */
    double wx, wy, wz; /* angular velocity (the body's) */
} tg_sphkin;

/* Element spheres, structure of arrays, in body order (a body's spheres are
 * consecutive after every rebuild). */
typedef struct tg_spheres {
    int n, cap;
    uint32_t *pid;   /* persistent id */
    int32_t *body;   /* current body index */
    int32_t *local;  /* index within the body's shape */
    int32_t *mat;
    double *rad;
    double *mass;    /* mass of the whole cluster (SPEC §1.2) */
    tg_sphkin *kin;  /* position, velocity, spin (below) */
    double *x0, *y0, *z0; /* position at the last rebuild */
    int32_t *near;   /* k >= 0 if within radius + skin of a wall at the last
                        rebuild (only these can touch a wall before the next
                        one): the sphere is nlist[k]; else -1 */
    int nnear, near_cap;
    int32_t *nlist;  /* the near spheres, ascending */
    double *wrec;    /* 6 per near sphere: force and torque of its wall contacts */
    /* wall-contact history of the near spheres only (a sphere away from the
     * walls has none): TG_WALL_SLOTS slots per near sphere k */
    int32_t *wkey;   /* wall * 256 + feature, -1 when empty */
    double *wxi;     /* 3 per slot */
    double *wf;      /* 3 per slot: force on the sphere from that wall contact;
                        kept only after tg_sim_record_wall_forces */
    int32_t *okey;   /* keys and springs as the last rebuild left them, while */
    double *oxi;     /* the next one moves them over (tg_wall_mark_near) */
    int hist_cap, old_cap; /* near spheres' worth in wkey.., in okey.. */
} tg_spheres;

/* Rigid bodies, structure of arrays, in insertion order. */
typedef struct tg_bodies {
    int n, cap;
    int64_t *id;
    int32_t *shape;
    int32_t *mat;
    double *mass;
    tg_vec3 *inertia;  /* principal moments */
    double *inv_mass;  /* 1 / mass and 1 / inertia, derived (not in checkpoints): */
    tg_vec3 *inv_inertia; /* divides are slow, and on the integrator's critical path */
    tg_vec3 *pos, *vel;
    tg_quat *q;
    tg_vec3 *angmom;   /* world-frame angular momentum */
    tg_vec3 *force, *torque;
    /* 1: a copy of a body another process steps (a run on MPI ranks:
     * step/ranks.c); the integrator leaves it, its owner sends its state */
    uint8_t *ghost;
    int32_t *first;    /* spheres of body b: sph_of[first[b] + k] */
    int32_t *sph_of;   /* current sphere index of (body, k) */
    int sph_cap;       /* entries of sph_of */
} tg_bodies;

#endif
