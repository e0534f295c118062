/* wall.c: analytic walls.
 *
 * Two kinds cover every vessel of SPEC §1.6:
 *  - an infinite plane;
 *  - a surface of revolution about the z axis, given by a polyline profile in
 *    the (r, z) half-plane: a cylinder is a vertical segment, a cone frustum a
 *    sloping one, a flat floor or a disc with a hole a horizontal one, the
 *    shutter a horizontal segment from the axis to the outlet's rim.
 * The closest point of a surface of revolution to a point lies in the
 * point's meridian half-plane, so the 3D contact is a 2D closest-point
 * problem on the profile. Each face (segment) and each vertex (edge circle)
 * is a feature. On a convex edge a vertex counts only where the sphere lies
 * beyond both of its faces, so a sphere on a rim gets exactly one force,
 * along the shortest distance to the rim, never one from each face; in a
 * concave corner each face keeps its own contact, the vertex standing in
 * for a face whose end the centre has passed.
 */
#include "wall.h"
#include "core/loop.h"
#include <stdlib.h>
#include <string.h>

static int hit_plane(const tg_wall *w, int wi, tg_vec3 c, double rad, tg_wallhit *out)
{
    double d = v3_dot(v3_sub(c, w->point), w->normal);
    if (d >= rad)
        return 0;
    out->key = wi * 256;
    out->overlap = rad - d;
    out->normal = w->normal;
    return 1;
}

/* 2D closest point: returns the distance from q to P and the unit direction
 * from P to q in (dr, dz), falling back to (fr, fz) when q lies on P. */
static double dir2(double qr, double qz, double pr, double pz, double fr, double fz,
                   double *dr, double *dz)
{
    double ar = qr - pr, az = qz - pz;
    double d = sqrt(ar * ar + az * az);
    if (d > 1e-300) {
        *dr = ar / d;
        *dz = az / d;
    } else {
        *dr = fr;
        *dz = fz;
    }
    return d;
}

/* What the contact test needs of the profile alone, computed once when the
 * wall is made, in the same operations as the test used to do per call (so
 * the same bits): for segment k (points k, k+1) its direction (br, bz),
 * squared length and length, and its left normal; for vertex v between two
 * segments the turn of the profile and the direction that tells on which
 * side of the edge a centre lies. Square roots and divides are most of the
 * test's cost otherwise. */
enum { G_BR, G_BZ, G_LEN2, G_LEN, G_FR, G_FZ, G_TURN, G_SR, G_SZ, G_ILEN2, TG_GEO };

static void profile_geometry(tg_wall *w)
{
    const double *r = w->r, *z = w->z;
    int nseg = w->npts - 1;
    for (int k = 0; k <= nseg; k++) {
        double *g = w->geo + (size_t)k * TG_GEO;
        for (int e = 0; e < TG_GEO; e++)
            g[e] = 0.0;
        if (k < nseg) {
            double br = r[k + 1] - r[k], bz = z[k + 1] - z[k];
            double len2 = br * br + bz * bz, len = sqrt(len2);
            g[G_BR] = br;
            g[G_BZ] = bz;
            g[G_LEN2] = len2;
            g[G_LEN] = len;
            g[G_ILEN2] = 1.0 / len2;
            g[G_FR] = -bz / len;
            g[G_FZ] = br / len;
        }
        if (k > 0 && k < nseg) {
            double ar = r[k] - r[k - 1], az = z[k] - z[k - 1];
            double br = r[k + 1] - r[k], bz = z[k + 1] - z[k];
            double la = sqrt(ar * ar + az * az), lb = sqrt(br * br + bz * bz);
            g[G_TURN] = ar * bz - az * br; /* > 0: the profile turns left here */
            g[G_SR] = -az / la - bz / lb;
            g[G_SZ] = ar / la + br / lb;
        }
    }
}

/* A sphere of radius rad touches no feature of a profile farther than this
 * from it in the meridian plane, squared: rad with a margin far above the
 * rounding of the distances (1e-9 of rad), so that a feature passed over
 * for it is one that hit_profile's own test would reject. */
static inline double close_lim(double rad)
{
    const double lim = rad * (1.0 + 1e-9) + 1e-12;
    return lim * lim;
}

/* 0 if the point (rho, z) of the meridian plane lies farther from segment k
 * than sqrt(lim), by its distance to the nearest point of the segment
 * (computed without divides). That point is nearer than any other of the
 * segment, its ends included, so neither the segment's face nor its two
 * vertices can touch a sphere there. */
static inline int seg_close(const tg_wall *w, int k, double rho, double z, double lim)
{
    const double *g = w->geo + (size_t)k * TG_GEO;
    const double ar = w->r[k], az = w->z[k], br = g[G_BR], bz = g[G_BZ];
    double t = ((rho - ar) * br + (z - az) * bz) * g[G_ILEN2];
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    const double dr = rho - (ar + t * br), dz = z - (az + t * bz);
    return dr * dr + dz * dz < lim;
}

static int hit_profile(const tg_wall *w, int wi, tg_vec3 c, double rad, tg_wallhit *out, int max)
{
    double rho = sqrt(c.x * c.x + c.y * c.y);
    tg_vec3 er = rho > 1e-300 ? v3(c.x / rho, c.y / rho, 0.0) : v3(1.0, 0.0, 0.0);
    int nseg = w->npts - 1, nh = 0;
    double tpar[128];
    /* Most near-wall spheres are near one segment of the profile: the
     * others are passed over by seg_close before the divide and the square
     * root of the test (the cluster bed's wall share 13 -> 11%, the same
     * contacts: docs/performance.md). */
    unsigned char near_k[128];
    int k0 = w->first_seg;
    const double lim = close_lim(rad);
    for (int k = k0; k < nseg; k++) {
        const double *g = w->geo + (size_t)k * TG_GEO;
        double ar = w->r[k], az = w->z[k], br = g[G_BR], bz = g[G_BZ];
        near_k[k] = seg_close(w, k, rho, c.z, lim);
        if (!near_k[k])
            continue;
        double t = ((rho - ar) * br + (c.z - az) * bz) / g[G_LEN2];
        tpar[k] = t;
        if (t <= 0.0 || t >= 1.0 || nh >= max)
            continue;
        double dr, dz;
        /* fallback normal: the segment's left normal */
        double d = dir2(rho, c.z, ar + t * br, az + t * bz, g[G_FR], g[G_FZ], &dr, &dz);
        if (d >= rad)
            continue;
        out[nh].key = wi * 256 + 2 * k + 1;
        out[nh].overlap = rad - d;
        out[nh].normal = v3_axpy(v3_scale(er, dr), dz, v3(0, 0, 1));
        nh++;
    }
    for (int v = k0; v <= nseg && nh < max; v++) {
        /* Beyond a face's end its nearest point is this vertex. On the convex
         * side of an edge (a rim) the vertex is the contact only where the
         * centre is beyond both faces; on the concave side (a corner) it
         * stands for the face whose end the centre has passed. */
        if ((v > k0 && !near_k[v - 1]) || (v < nseg && !near_k[v])) /* and tpar unset */
            continue;
        int beyond_a = v == k0 || tpar[v - 1] >= 1.0;
        int beyond_b = v == nseg || tpar[v] <= 0.0;
        int concave = 0;
        if (v > k0 && v < nseg) {
            const double *g = w->geo + (size_t)v * TG_GEO;
            double side = (rho - w->r[v]) * g[G_SR] + (c.z - w->z[v]) * g[G_SZ];
            concave = g[G_TURN] * side > 0.0;
        }
        if (concave ? !(beyond_a || beyond_b) : !(beyond_a && beyond_b))
            continue;
        /* fallback for a centre exactly on the edge: straight up */
        double fr = 0.0, fz = 1.0;
        double dr, dz;
        double d = dir2(rho, c.z, w->r[v], w->z[v], fr, fz, &dr, &dz);
        if (d >= rad)
            continue;
        out[nh].key = wi * 256 + 2 * v;
        out[nh].overlap = rad - d;
        out[nh].normal = v3_axpy(v3_scale(er, dr), dz, v3(0, 0, 1));
        nh++;
    }
    return nh;
}

/* 0 if a sphere of radius rad at c certainly does not touch wall w: it is
 * far (seg_close) from every segment, so hit_profile would find nothing
 * and the near-wall list is the same. For the rebuild's marking, which
 * asks this of every sphere. */
int tg_wall_may_touch(const tg_wall *w, tg_vec3 c, double rad)
{
    if (w->type != TG_WALL_PROFILE)
        return 1;
    const double rho = sqrt(c.x * c.x + c.y * c.y), lim = close_lim(rad);
    for (int k = w->first_seg; k < w->npts - 1; k++)
        if (seg_close(w, k, rho, c.z, lim))
            return 1;
    return 0;
}

int tg_wall_hits(const tg_wall *w, int wall_index, tg_vec3 c, double rad, tg_wallhit *out, int max)
{
    if (max <= 0)
        return 0;
    switch (w->type) {
    case TG_WALL_PLANE: return hit_plane(w, wall_index, c, rad, out);
    case TG_WALL_PROFILE: return hit_profile(w, wall_index, c, rad, out, max);
    }
    return 0;
}

/* Room for n near spheres' wall slots (wf may be NULL, or point at NULL:
 * not kept). */
static int grow_hist(int32_t **key, double **xi, double **wf, int *cap, int n)
{
    if (n <= *cap)
        return 0;
    int c = *cap ? *cap : 256;
    while (c < n)
        c *= 2;
    int32_t *k = realloc(*key, (size_t)c * TG_WALL_SLOTS * sizeof *k);
    if (k)
        *key = k;
    double *x = k ? realloc(*xi, (size_t)c * 3 * TG_WALL_SLOTS * sizeof *x) : NULL;
    if (x)
        *xi = x;
    const int want = wf && *wf;
    double *f = x && want ? realloc(*wf, (size_t)c * 3 * TG_WALL_SLOTS * sizeof *f) : NULL;
    if (f)
        *wf = f;
    if (!k || !x || (want && !f))
        return -1;
    *cap = c;
    return 0;
}

void tg_wall_history_retire(tg_spheres *S)
{
    int32_t *k = S->wkey;
    double *x = S->wxi;
    int c = S->hist_cap;
    S->wkey = S->okey;
    S->wxi = S->oxi;
    S->hist_cap = S->old_cap;
    S->okey = k;
    S->oxi = x;
    S->old_cap = c;
}

int tg_wall_history_reserve(tg_spheres *S, int n, int old)
{
    return old ? grow_hist(&S->okey, &S->oxi, NULL, &S->old_cap, n)
               : grow_hist(&S->wkey, &S->wxi, &S->wf, &S->hist_cap, n);
}

/* Marks the spheres that may touch a wall before the next rebuild: those
 * within radius + skin of one, measured from their positions at the rebuild
 * (x0), which they leave by less than skin/2. Removing a profile's leading
 * segment (opening the shutter) only moves walls away, so the marks stay
 * safe; enabling a wall forces a rebuild. Only these spheres keep wall
 * slots: a sphere away from every wall has no wall contact to remember. */
int tg_wall_mark_near(tg_spheres *S, const tg_wall *walls, int nwalls, double skin)
{
    /* near[s] = o (the old history's index, or -1) becomes o + 2 if the
     * sphere is near, -(o + 2) if not, until the list below is made */
    TG_FOR(S->n, s,
        tg_wallhit h[TG_WALL_SLOTS];
        tg_vec3 c = v3(S->x0[s], S->y0[s], S->z0[s]);
        int near = 0;
        for (int w = 0; w < nwalls && !near; w++)
            if (walls[w].enabled && tg_wall_may_touch(&walls[w], c, S->rad[s] + skin))
                near = tg_wall_hits(&walls[w], w, c, S->rad[s] + skin, h, TG_WALL_SLOTS) > 0;
        S->near[s] = near ? S->near[s] + 2 : -(S->near[s] + 2);
    );
    int k = 0;
    for (int s = 0; s < S->n; s++)
        k += S->near[s] > 0;
    if (k > S->near_cap) {
        int cap = S->near_cap ? S->near_cap : 256;
        while (cap < k)
            cap *= 2;
        int32_t *nl = realloc(S->nlist, (size_t)cap * sizeof *nl);
        if (nl)
            S->nlist = nl;
        double *wr = realloc(S->wrec, (size_t)cap * 6 * sizeof *wr);
        if (wr)
            S->wrec = wr;
        if (!nl || !wr)
            return -1;
        S->near_cap = cap;
    }
    if (tg_wall_history_reserve(S, k, 0))
        return -1;
    /* the list of near spheres in sphere order, each with its history moved
     * over (contacts with walls switched off end here) */
    k = 0;
    for (int s = 0; s < S->n; s++) {
        int v = S->near[s], o = (v > 0 ? v : -v) - 2;
        if (v < 0) {
            S->near[s] = -1;
            continue;
        }
        S->near[s] = k;
        S->nlist[k] = s;
        size_t to = (size_t)k * TG_WALL_SLOTS, from = (size_t)o * TG_WALL_SLOTS;
        for (int q = 0; q < TG_WALL_SLOTS; q++) {
            S->wkey[to + q] = o >= 0 ? S->okey[from + q] : -1;
            for (int d = 0; d < 3; d++) {
                S->wxi[3 * (to + q) + d] = o >= 0 ? S->oxi[3 * (from + q) + d] : 0.0;
                if (S->wf) /* written again by the wall pass that follows */
                    S->wf[3 * (to + q) + d] = 0.0;
            }
        }
        k++;
    }
    S->nnear = k;
    return 0;
}

int tg_wall_plane(tg_wall *w, const double point[3], const double normal[3], int material)
{
    double n = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(n > 0.0))
        return -1;
    memset(w, 0, sizeof *w);
    w->enabled = 1;
    w->type = TG_WALL_PLANE;
    w->mat = material;
    w->point = v3(point[0], point[1], point[2]);
    w->normal = v3(normal[0] / n, normal[1] / n, normal[2] / n);
    return 0;
}

int tg_wall_profile(tg_wall *w, int npts, const double *r, const double *z, int material)
{
    if (npts < 2 || npts > 128)
        return -1;
    for (int k = 0; k < npts; k++)
        if (!(r[k] >= 0.0))
            return -1;
    for (int k = 0; k + 1 < npts; k++)
        if (r[k] == r[k + 1] && z[k] == z[k + 1])
            return -1;
    double *rr = malloc((size_t)npts * sizeof *rr), *zz = malloc((size_t)npts * sizeof *zz);
    double *geo = malloc((size_t)npts * TG_GEO * sizeof *geo);
    if (!rr || !zz || !geo) {
        free(rr);
        free(zz);
        free(geo);
        return -1;
    }
    memcpy(rr, r, (size_t)npts * sizeof *rr);
    memcpy(zz, z, (size_t)npts * sizeof *zz);
    memset(w, 0, sizeof *w);
    w->enabled = 1;
    w->type = TG_WALL_PROFILE;
    w->mat = material;
    w->npts = npts;
    w->r = rr;
    w->z = zz;
    w->geo = geo;
    profile_geometry(w);
    return 0;
}

void tg_wall_free(tg_wall *w)
{
    free(w->r);
    free(w->z);
    free(w->geo);
}
