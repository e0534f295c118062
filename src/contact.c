/* contact.c: contact forces of all sphere pairs and sphere–wall contacts.
 *
 * Sums stay deterministic at any thread count: every pair writes its force
 * and torques into its own record (pairs.h), every sphere near a wall its
 * wall contacts into one (tg_contact_walls); then each body adds, sphere by
 * sphere, that sphere's records as owner, then as partner (each in list
 * order), then its wall record (tg_sphere_force, in tg_body_finish). No
 * value is written by two threads and no sum depends on the schedule.
 */
#include "contact.h"
#include "pairs.h"
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_num_threads(void) { return 1; }
static int omp_get_thread_num(void) { return 0; }
#endif

void tg_pairconst_set(tg_pairconst *pc, const tg_material *a, const tg_material *b)
{
    double Ga = a->E / (2.0 * (1.0 + a->nu)), Gb = b->E / (2.0 * (1.0 + b->nu));
    pc->Ystar = 1.0 / ((1.0 - a->nu * a->nu) / a->E + (1.0 - b->nu * b->nu) / b->E);
    pc->Gstar = 1.0 / ((2.0 - a->nu) / Ga + (2.0 - b->nu) / Gb);
    /* Mixed pairs (particle-wall of another material) take the mean of e and
     * of mu: docs/model.md. */
    double e = 0.5 * (a->e + b->e);
    pc->mu = 0.5 * (a->mu + b->mu);
    double le = log(e);
    double beta = le / sqrt(le * le + M_PI * M_PI);
    pc->damp = 2.0 * sqrt(5.0 / 6.0) * fabs(beta);
    pc->t_over_n = sqrt(4.0 * pc->Gstar / pc->Ystar);
}

int tg_simd_level(void)
{
    int level = 0;
#ifdef TG_SIMD_LEVELS
    __builtin_cpu_init();
    level = __builtin_cpu_supports("x86-64-v4") ? 4 : __builtin_cpu_supports("x86-64-v3") ? 3 : 0;
#endif
    const char *cap = getenv("TG_SIMD");
    if (cap && *cap) {
        int c = atoi(cap);
        if (c < level)
            level = c >= 4 ? 4 : c >= 3 ? 3 : 0;
    }
    return level;
}

const char *tg_sim_simd_name(const tg_sim *sim)
{
    return sim->simd >= 4 ? "x86-64-v4" : sim->simd >= 3 ? "x86-64-v3" : "baseline";
}

static void pair_chunk(tg_sim *sim, int lo, int hi, const tg_pairconst *pc1, const double *u1,
                       int *contacts, double *maxov)
{
#ifdef TG_SIMD_LEVELS
    if (sim->simd >= 4) {
        tg_pairs_x86v4(sim, lo, hi, pc1, u1, contacts, maxov);
        return;
    }
    if (sim->simd >= 3) {
        tg_pairs_x86v3(sim, lo, hi, pc1, u1, contacts, maxov);
        return;
    }
#endif
    tg_pairs_base(sim, lo, hi, pc1, u1, contacts, maxov);
}

void tg_contact_prepare(tg_sim *sim)
{
    const tg_spheres *S = &sim->s;
    int mat1 = S->n > 0 ? S->mat[0] : -1, same = S->n > 0;
    for (int s = 1; s < S->n; s++) {
        mat1 = S->mat[s] == mat1 ? mat1 : -1;
        same &= S->rad[s] == S->rad[0] && S->mass[s] == S->mass[0];
    }
    sim->mat1 = mat1;
    sim->same_rm = same;
    double r = same ? S->rad[0] : 0.0, m = same ? S->mass[0] : 0.0;
    sim->u1[0] = r;
    sim->u1[1] = m;
    sim->u1[2] = same ? r * r / (r + r) : 0.0;
    sim->u1[3] = same ? m * m / (m + m) : 0.0;
}

void tg_contact_pairs(tg_sim *sim)
{
    const int np = sim->p.n;
    int contacts = 0;
    double maxov = 0.0;
    const tg_pairconst *pc1 = sim->mat1 >= 0 ? &sim->pc[sim->mat1][sim->mat1] : NULL;
    const double *u1 = sim->same_rm ? sim->u1 : NULL;
    if (np <= TG_OMP_MIN) {
        pair_chunk(sim, 0, np, pc1, u1, &contacts, &maxov);
    } else {
        TG_PRAGMA(omp parallel reduction(+ : contacts) reduction(max : maxov))
        {
            int nt = omp_get_num_threads(), t = omp_get_thread_num();
            int lo = (int)((long)np * t / nt), hi = (int)((long)np * (t + 1) / nt);
            pair_chunk(sim, lo, hi, pc1, u1, &contacts, &maxov);
        }
    }
    sim->contacts = contacts;
    sim->max_overlap = maxov;
}

/* Wall contacts of sphere s, with history carried in its slots. Adds the
 * force and torque to *f and *t. */
static int sphere_walls(tg_sim *sim, int s, tg_vec3 *f, tg_vec3 *t, double *maxov)
{
    tg_spheres *S = &sim->s;
    tg_wallhit hits[TG_WALL_SLOTS];
    int nh = 0;
    tg_vec3 c = v3(S->x[s], S->y[s], S->z[s]);
    double r = S->rad[s];
    for (int w = 0; w < sim->nwalls && nh < TG_WALL_SLOTS; w++)
        if (sim->walls[w].enabled)
            nh += tg_wall_hits(&sim->walls[w], w, c, r, hits + nh, TG_WALL_SLOTS - nh);

    int32_t *okey = S->wkey + (size_t)s * TG_WALL_SLOTS;
    double *oxi = S->wxi + (size_t)s * 3 * TG_WALL_SLOTS;
    int32_t nkey[TG_WALL_SLOTS];
    double nxi[3 * TG_WALL_SLOTS];
    int used[TG_WALL_SLOTS] = {0};
    /* Same feature first, then a neighbouring feature of the same wall, so
     * a sphere rolling from a face over an edge keeps its spring. */
    for (int h = 0; h < nh; h++) {
        int from = -1;
        for (int k = 0; k < TG_WALL_SLOTS; k++)
            if (!used[k] && okey[k] == hits[h].key) { from = k; break; }
        if (from < 0)
            for (int k = 0; k < TG_WALL_SLOTS; k++) {
                int32_t ok = okey[k];
                if (used[k] || ok < 0 || ok / 256 != hits[h].key / 256)
                    continue;
                int df = ok % 256 - hits[h].key % 256;
                int still = 0;
                for (int g = 0; g < nh; g++)
                    if (hits[g].key == ok) still = 1;
                if ((df == 1 || df == -1) && !still) { from = k; break; }
            }
        nkey[h] = hits[h].key;
        if (from >= 0) {
            used[from] = 1;
            memcpy(nxi + 3 * h, oxi + 3 * from, 3 * sizeof(double));
        } else {
            nxi[3 * h] = nxi[3 * h + 1] = nxi[3 * h + 2] = 0.0;
        }
    }

    tg_vec3 v = v3(S->vx[s], S->vy[s], S->vz[s]);
    tg_vec3 om = v3(S->wx[s], S->wy[s], S->wz[s]);
    for (int h = 0; h < nh; h++) {
        tg_vec3 n = v3_scale(hits[h].normal, -1.0); /* sphere -> wall */
        double delta = hits[h].overlap;
        double a = r - 0.5 * delta;
        tg_vec3 vrel = v3_add(v, v3_cross(om, v3_scale(n, a)));
        const tg_pairconst *pc = &sim->pc[S->mat[s]][sim->walls[hits[h].key / 256].mat];
        double fn;
        tg_vec3 fw = tg_hertz_mindlin(n, delta, vrel, r, S->mass[s], pc, nxi + 3 * h,
                                      sim->par.dt, sim->par.no_pull, &fn);
        *f = v3_add(*f, fw);
        *t = v3_add(*t, v3_scale(v3_cross(n, fw), a));
        if (S->wf) {
            double *o = S->wf + ((size_t)s * TG_WALL_SLOTS + h) * 3;
            o[0] = fw.x; o[1] = fw.y; o[2] = fw.z;
        }
        if (delta / r > *maxov)
            *maxov = delta / r;
    }
    if (S->wf)
        for (int k = nh; k < TG_WALL_SLOTS; k++)
            memset(S->wf + ((size_t)s * TG_WALL_SLOTS + k) * 3, 0, 3 * sizeof(double));
    for (int k = 0; k < TG_WALL_SLOTS; k++) {
        okey[k] = k < nh ? nkey[k] : -1;
        for (int d = 0; d < 3; d++)
            oxi[3 * k + d] = k < nh ? nxi[3 * k + d] : 0.0;
    }
    return nh;
}

void tg_contact_walls(tg_sim *sim)
{
    tg_spheres *S = &sim->s;
    int wall_contacts = 0;
    double maxov = sim->max_overlap;
    TG_FOR_R(S->nnear, k, reduction(+ : wall_contacts) reduction(max : maxov),
        tg_vec3 f = v3(0, 0, 0), t = v3(0, 0, 0);
        wall_contacts += sphere_walls(sim, S->nlist[k], &f, &t, &maxov);
        double *w = S->wrec + 6 * (size_t)k;
        w[0] = f.x; w[1] = f.y; w[2] = f.z;
        w[3] = t.x; w[4] = t.y; w[5] = t.z;
    );
    sim->wall_contacts = wall_contacts;
    sim->max_overlap = maxov;
}

void tg_sim_wall_forces(const tg_sim *sim, double *out)
{
    const tg_spheres *S = &sim->s;
    memset(out, 0, 3 * (size_t)sim->nwalls * sizeof *out);
    if (!S->wf)
        return;
    /* in sphere order: a fixed-order sum */
    for (int s = 0; s < S->n; s++)
        for (int k = 0; k < TG_WALL_SLOTS; k++) {
            int32_t key = S->wkey[(size_t)s * TG_WALL_SLOTS + k];
            if (key < 0)
                continue;
            const double *f = S->wf + ((size_t)s * TG_WALL_SLOTS + k) * 3;
            for (int d = 0; d < 3; d++)
                out[3 * (key / 256) + d] -= f[d]; /* the wall feels the opposite */
        }
}
