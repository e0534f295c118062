/* insert.c: random insertion of clusters without overlap.
 *
 * Centres of mass are uniform in the cylindrical region, orientations uniform
 * on the unit quaternions (Shoemake's method), shapes drawn by their case
 * fractions. A candidate is accepted only if none of its spheres touches a
 * wall, lies outside the vessel, or overlaps any sphere present or placed
 * before it in the batch. The random stream is xoshiro256** seeded through
 * splitmix64: one stream per run, saved with the run, so insertion is
 * reproducible.
 */
#include "run.h"
#include <stdlib.h>
#include <string.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void tg_rng_seed(uint64_t s[4], uint64_t seed)
{
    for (int k = 0; k < 4; k++)
        s[k] = splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

/* uniform in [0, 1) with 53 random bits */
double tg_rng_uniform(uint64_t s[4])
{
    uint64_t r = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return (double)(r >> 11) * 0x1.0p-53;
}

/* A uniform random rotation (Shoemake 1992). */
static tg_quat random_quat(uint64_t s[4])
{
    double u1 = tg_rng_uniform(s), u2 = tg_rng_uniform(s), u3 = tg_rng_uniform(s);
    double a = sqrt(1.0 - u1), b = sqrt(u1);
    tg_quat q = {b * cos(2 * M_PI * u3), a * sin(2 * M_PI * u2), a * cos(2 * M_PI * u2),
                 b * sin(2 * M_PI * u3)};
    return q;
}

/* A coarse hash grid of the spheres near the region, with room for the
 * batch's own spheres: head per cell, next per sphere. */
typedef struct {
    double lo[3], cell;
    int dim[3];
    int *head, *next, n, cap;
    double *x; /* 4 per sphere: x y z r */
} hgrid;

static int hgrid_cell(const hgrid *g, const double p[3])
{
    int c[3];
    for (int d = 0; d < 3; d++) {
        c[d] = (int)floor((p[d] - g->lo[d]) / g->cell);
        if (c[d] < 0) c[d] = 0;
        if (c[d] >= g->dim[d]) c[d] = g->dim[d] - 1;
    }
    return (c[2] * g->dim[1] + c[1]) * g->dim[0] + c[0];
}

static int hgrid_add(hgrid *g, const double p[3], double r)
{
    if (g->n == g->cap) {
        int cap = g->cap ? 2 * g->cap : 1024;
        int *nn = realloc(g->next, (size_t)cap * sizeof *nn);
        if (!nn) return -1;
        g->next = nn;
        double *nx = realloc(g->x, 4 * (size_t)cap * sizeof *nx);
        if (!nx) return -1;
        g->x = nx;
        g->cap = cap;
    }
    int c = hgrid_cell(g, p);
    memcpy(g->x + 4 * g->n, p, 3 * sizeof *p);
    g->x[4 * g->n + 3] = r;
    g->next[g->n] = g->head[c];
    g->head[c] = g->n++;
    return 0;
}

static int hgrid_overlaps(const hgrid *g, const double p[3], double r)
{
    int c[3];
    for (int d = 0; d < 3; d++) {
        c[d] = (int)floor((p[d] - g->lo[d]) / g->cell);
        if (c[d] < 0) c[d] = 0;
        if (c[d] >= g->dim[d]) c[d] = g->dim[d] - 1;
    }
    for (int z = c[2] - 1; z <= c[2] + 1; z++)
        for (int y = c[1] - 1; y <= c[1] + 1; y++)
            for (int x = c[0] - 1; x <= c[0] + 1; x++) {
                if (x < 0 || y < 0 || z < 0 || x >= g->dim[0] || y >= g->dim[1] || z >= g->dim[2])
                    continue;
                for (int k = g->head[(z * g->dim[1] + y) * g->dim[0] + x]; k >= 0; k = g->next[k]) {
                    const double *q = g->x + 4 * k;
                    double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2], rr = q[3] + r;
                    if (dx * dx + dy * dy + dz * dz < rr * rr)
                        return 1;
                }
            }
    return 0;
}

/* Inside the vessel and clear of every wall. */
static int clear_of_walls(const tg_run *run, const double p[3], double r)
{
    if (p[2] - r < 0.0 || p[2] + r > run->z_top)
        return 0;
    double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
    double rw = run->r_out + p[2] / run->tan_cone; /* cone radius at this height */
    if (rw > run->R) rw = run->R;
    if (rho + r > rw)
        return 0;
    tg_wallhit h[TG_WALL_SLOTS];
    tg_vec3 c = v3(p[0], p[1], p[2]);
    const tg_sim *sim = run->sim;
    for (int w = 0; w < sim->nwalls; w++)
        if (sim->walls[w].enabled && tg_wall_hits(&sim->walls[w], w, c, r, h, TG_WALL_SLOTS))
            return 0;
    return 1;
}

static int pick_shape(tg_run *run)
{
    double u = tg_rng_uniform(run->rng), acc = 0.0;
    for (int k = 0; k < run->c.nshapes; k++) {
        acc += run->c.fraction[k];
        if (u < acc)
            return k;
    }
    return run->c.nshapes - 1;
}

int tg_run_insert(tg_run *run, int n, double z_lo, double z_hi, char *why, size_t whylen)
{
    tg_sim *sim = run->sim;
    const tg_spheres *S = &sim->s;
    if (why && whylen) why[0] = '\0';
    int want = n > 0 ? n : run->c.count - run->inserted;
    if (want > run->c.count - run->inserted)
        want = run->c.count - run->inserted;
    if (want <= 0)
        return 0;
    hgrid g;
    memset(&g, 0, sizeof g);
    g.cell = 2.0 * sim->rmax;
    g.lo[0] = g.lo[1] = -run->R - g.cell;
    g.lo[2] = z_lo - 2 * run->bound - g.cell;
    g.dim[0] = g.dim[1] = (int)(2 * (run->R + g.cell) / g.cell) + 1;
    g.dim[2] = (int)((z_hi - z_lo + 4 * run->bound + 2 * g.cell) / g.cell) + 1;
    size_t nc = (size_t)g.dim[0] * g.dim[1] * g.dim[2];
    g.head = malloc(nc * sizeof *g.head);
    if (!g.head) {
        if (why) snprintf(why, whylen, "out of memory");
        return 0;
    }
    for (size_t k = 0; k < nc; k++) g.head[k] = -1;
    for (int i = 0; i < S->n; i++) {
        double p[3] = {S->x[i], S->y[i], S->z[i]};
        if (p[2] >= g.lo[2] - sim->rmax && p[2] <= z_hi + 2 * run->bound + sim->rmax)
            hgrid_add(&g, p, S->rad[i]);
    }

    int placed = 0, fails = 0;
    double rc = run->R; /* COM radius: spheres are checked one by one below */
    /* the shape is drawn once per cluster, not per try, or crowding would
     * favour the shapes that fit more easily */
    int k = pick_shape(run);
    while (placed < want && fails < run->c.max_attempts) {
        const tg_shape *sh = sim->shapes[run->shape_id[k]];
        double u = tg_rng_uniform(run->rng), ph = 2 * M_PI * tg_rng_uniform(run->rng);
        double rr = rc * sqrt(u);
        double com[3] = {rr * cos(ph), rr * sin(ph), z_lo + (z_hi - z_lo) * tg_rng_uniform(run->rng)};
        tg_quat q = random_quat(run->rng);
        double m[9];
        quat_to_mat(q, m);
        double pos[64][3];
        int ok = sh->n <= 64;
        for (int s = 0; ok && s < sh->n; s++) {
            tg_vec3 r = mat_mul(m, v3(sh->pos[3 * s], sh->pos[3 * s + 1], sh->pos[3 * s + 2]));
            pos[s][0] = com[0] + r.x; pos[s][1] = com[1] + r.y; pos[s][2] = com[2] + r.z;
            ok = clear_of_walls(run, pos[s], sh->rad[s]) &&
                 !hgrid_overlaps(&g, pos[s], sh->rad[s]);
        }
        if (!ok) {
            fails++;
            continue;
        }
        fails = 0;
        double qq[4] = {q.w, q.x, q.y, q.z}, v[3] = {0, 0, -run->c.insert_speed}, w[3] = {0, 0, 0};
        int64_t id = tg_sim_add_body(sim, run->shape_id[k], run->mat_p, com, qq, v, w);
        if (id < 0) {
            if (why) snprintf(why, whylen, "out of memory");
            break;
        }
        for (int s = 0; s < sh->n; s++)
            hgrid_add(&g, pos[s], sh->rad[s]);
        tg_cluster_rec *cr = &run->cl[id];
        cr->shape = k;
        cr->mass = sim->b.mass[sim->b.n - 1];
        cr->layer = -1;
        cr->exit_time = -1.0;
        run->inserted++;
        run->inserted_mass += cr->mass;
        placed++;
        k = pick_shape(run);
    }
    if (placed < want && why && !why[0])
        snprintf(why, whylen,
                 "placed %d of %d clusters: %d random tries in a row found no free spot in the "
                 "region z = %.3f .. %.3f m (r <= %.3f m); the region is too small or too full",
                 placed, want, run->c.max_attempts, z_lo, z_hi, run->R);
    free(g.head);
    free(g.next);
    free(g.x);
    return placed;
}
