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
#include "space/hgrid.h"
#include "insert.h"
#include "run_state.h"
#include "step/ranks.h"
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

int tg_insert_batch(tg_run *run, int n, double z_lo, double z_hi, char *why, size_t whylen)
{
    tg_sim *sim = run->sim;
    const tg_spheres *S = &sim->s;
    if (why && whylen) why[0] = '\0';
    run->ent_step = -1; /* the bed changes within this step */
    int want = n > 0 ? n : run->c.count - run->inserted;
    if (want > run->c.count - run->inserted)
        want = run->c.count - run->inserted;
    if (want <= 0)
        return 0;
    /* the spheres near the region, with room for the batch's own */
    tg_hgrid g;
    const double glo[3] = {-run->R, -run->R, z_lo - 2 * run->bound};
    const double ghi[3] = {run->R, run->R, z_hi + 2 * run->bound};
    if (tg_hgrid_init(&g, 2.0 * sim->rmax, glo, ghi)) {
        if (why) snprintf(why, whylen, "out of memory");
        return 0;
    }
    /* every rank's (a ghost's are its owner's too): each rank then places
     * the same clusters from the same stream */
    size_t nnear = 0, cap = 0;
    double *near = NULL;
    int oom = 0;
    for (int i = 0; i < S->n; i++) {
        const double z = S->kin[i].z;
        if (sim->b.ghost[S->body[i]] || z < g.lo[2] - sim->rmax ||
            z > z_hi + 2 * run->bound + sim->rmax)
            continue;
        if ((oom = tg_grow((void **)&near, &cap, 4 * (nnear + 1), sizeof *near)) != 0)
            break;
        const double q[4] = {S->kin[i].x, S->kin[i].y, z, S->rad[i]};
        memcpy(near + 4 * nnear++, q, sizeof q);
    }
    const unsigned char *all = NULL;
    size_t bytes = 0;
    /* out of memory or not, this rank takes part in the exchange */
    oom |= tg_ranks_allgather(sim, near, 4 * nnear * sizeof *near, &all, &bytes) != 0;
    for (size_t k = 0; !oom && k < bytes / (4 * sizeof(double)); k++) {
        double q[4];
        memcpy(q, all + k * sizeof q, sizeof q);
        tg_hgrid_add(&g, q, q[3]);
    }
    free(near);
    if (oom) {
        tg_hgrid_free(&g);
        if (why) snprintf(why, whylen, "out of memory");
        return 0;
    }
    const int n0 = sim->b.n;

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
        const tg_mat3 m = quat_mat3(q);
        double pos[64][3];
        int ok = sh->n <= 64;
        for (int s = 0; ok && s < sh->n; s++) {
            const tg_vec3 r = tg_body_sphere_offset(sh, m, s);
            pos[s][0] = com[0] + r.x; pos[s][1] = com[1] + r.y; pos[s][2] = com[2] + r.z;
            ok = clear_of_walls(run, pos[s], sh->rad[s]) &&
                 !tg_hgrid_overlaps(&g, pos[s], sh->rad[s]);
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
            tg_hgrid_add(&g, pos[s], sh->rad[s]);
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
    tg_hgrid_free(&g);
    tg_ranks_adopt_new(sim, n0);
    return placed;
}
