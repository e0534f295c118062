/* wall.h: analytic walls (planes and revolved profiles), their contacts
 * with spheres, and the spheres' wall-contact histories (wall.c). */
#ifndef TG_WALL_H
#define TG_WALL_H

#include "tangle.h"
#include "physics/bodies.h"
#include <stddef.h>

#define TG_WALL_SLOTS 4 /* wall contacts remembered per sphere */

typedef enum { TG_WALL_PLANE = 1, TG_WALL_PROFILE = 2 } tg_wall_type;

typedef struct tg_wall {
    tg_wall_type type;
    int mat;
    int enabled;
    tg_vec3 point, normal;  /* plane */
    int npts;               /* profile */
    double *r, *z;
    double *geo;            /* TG_GEO per point, what hit_profile needs of the
                               profile alone (wall.c: profile_geometry) */
    int first_seg;          /* profile segments before this one are gone (an
                               opened shutter); feature numbers stay */
} tg_wall;

/* One contact between a sphere and a wall feature. */
typedef struct tg_wallhit {
    int32_t key;       /* wall * 256 + feature */
    double overlap;
    tg_vec3 normal;    /* unit, from the wall towards the sphere centre */
} tg_wallhit;


int tg_wall_hits(const tg_wall *w, int wall_index, tg_vec3 c, double rad, tg_wallhit *out, int max);
int tg_wall_may_touch(const tg_wall *w, tg_vec3 c, double rad); /* 0: certainly no hit */
/* A plane through point with that normal (not of zero length), or the
 * surface that the profile (r, z) of npts points (2 to 128, r >= 0, no two
 * in a row the same) makes about the z axis: *w made anew, switched on;
 * -1 if the geometry is refused or memory ran out. tg_wall_free frees what
 * a profile holds. */
int tg_wall_plane(tg_wall *w, const double point[3], const double normal[3], int material);
int tg_wall_profile(tg_wall *w, int npts, const double *r, const double *z, int material);
void tg_wall_free(tg_wall *w);
/* the near-wall spheres (within skin of one of the walls that are on) and their wall histories from the positions at the
 * last rebuild; on entry near[s] indexes sphere s's history in okey/oxi (or
 * is -1); -1: out of memory */
int tg_wall_mark_near(tg_spheres *S, const tg_wall *walls, int nwalls, double skin);
int tg_wall_history_reserve(tg_spheres *S, int n, int old); /* n near spheres' worth */
void tg_wall_history_retire(tg_spheres *S); /* the current histories become the old */

/* Sphere s's wall slots, or NULL if it is not near a wall (then it has none). */
static inline int32_t *tg_sphere_wkey(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 ? S->wkey + (size_t)S->near[s] * TG_WALL_SLOTS : NULL;
}
static inline double *tg_sphere_wxi(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 ? S->wxi + (size_t)S->near[s] * 3 * TG_WALL_SLOTS : NULL;
}
static inline double *tg_sphere_wf(const tg_spheres *S, int s)
{
    return S->near[s] >= 0 && S->wf ? S->wf + (size_t)S->near[s] * 3 * TG_WALL_SLOTS : NULL;
}

#endif
