/* wallpass.c: the wall contacts of the spheres near a wall (wallpass.h). */
#include "wallpass.h"
#include "pairs.h"
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* The wall contacts of sphere s = nlist[q] into the lanes from lane k0,
 * each with the spring it carries on from the sphere's slots; the slots'
 * keys become the new contacts' (their springs are stored back after the
 * lanes, tg_wallpass_range). Returns the number of contacts. */
static int sphere_walls(const tg_sim *sim, int s, int q, tg_wlanes *L, int k0)
{
    const tg_spheres *S = &sim->s;
    tg_wallhit hits[TG_WALL_SLOTS];
    int nh = 0;
    const tg_sphkin *kin = &S->kin[s];
    tg_vec3 c = v3(kin->x, kin->y, kin->z);
    /* where every sphere has one radius, mass and material (tg_contact_prepare)
     * the sphere's own are not read: the pair pass has not read them either,
     * and near-wall spheres lie apart, so each was a miss (the paper's
     * flowing bed: a third of the wall pass) */
    const double r = sim->same_rm ? sim->u1[0] : S->rad[s];
    const double mass = sim->same_rm ? sim->u1[1] : S->mass[s];
    const int mat = sim->mat1 >= 0 ? sim->mat1 : S->mat[s];
    for (int w = 0; w < sim->nwalls && nh < TG_WALL_SLOTS; w++)
        if (sim->walls[w].enabled)
            nh += tg_wall_hits(&sim->walls[w], w, c, r, hits + nh, TG_WALL_SLOTS - nh);

    int32_t *okey = S->wkey + (size_t)q * TG_WALL_SLOTS;
    const double *oxi = S->wxi + (size_t)q * 3 * TG_WALL_SLOTS;
    int used[TG_WALL_SLOTS] = {0};
    tg_vec3 v = v3(kin->vx, kin->vy, kin->vz);
    tg_vec3 om = v3(kin->wx, kin->wy, kin->wz);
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
        const int k = k0 + h;
        double *xi = L->xi + 3 * k;
        if (from >= 0) {
            used[from] = 1;
            memcpy(xi, oxi + 3 * from, 3 * sizeof(double));
        } else {
            xi[0] = xi[1] = xi[2] = 0.0;
        }
        tg_vec3 n = v3_scale(hits[h].normal, -1.0); /* sphere -> wall */
        double delta = hits[h].overlap;
        double a = r - 0.5 * delta;
        tg_vec3 vrel = v3_add(v, v3_cross(om, v3_scale(n, a)));
        L->n[0][k] = n.x; L->n[1][k] = n.y; L->n[2][k] = n.z;
        L->v[0][k] = vrel.x; L->v[1][k] = vrel.y; L->v[2][k] = vrel.z;
        L->delta[k] = delta;
        L->a[k] = a;
        L->R[k] = r;
        L->m[k] = mass;
        L->pc[k] = mat * TG_MAX_MAT + sim->walls[hits[h].key / 256].mat;
    }
    for (int k = 0; k < TG_WALL_SLOTS; k++)
        okey[k] = k < nh ? hits[k].key : -1;
    return nh;
}

/* The wall contacts of the near-wall spheres nlist[q0 .. q1): each writes
 * its one wall record, the force and torque of its contacts summed in slot
 * order. A chunk of spheres at a time: their contacts gathered, their force
 * law in lanes, then the sums. Returns the number of contacts. */
int tg_wallpass_range(tg_sim *sim, int q0, int q1, double *maxov)
{
    enum { CHUNK = TG_WLANES / TG_WALL_SLOTS };
    tg_spheres *S = &sim->s;
    tg_wlanes L; /* 20 KiB of the stack */
    int first[CHUNK + 1], total = 0;
    for (int c0 = q0; c0 < q1; c0 += CHUNK) {
        const int c1 = c0 + CHUNK < q1 ? c0 + CHUNK : q1;
        int n = 0;
        for (int q = c0; q < c1; q++) {
            first[q - c0] = n;
            n += sphere_walls(sim, S->nlist[q], q, &L, n);
        }
        first[c1 - c0] = n;
        TG_SIMD_CALL(sim->simd, tg_walls, sim, &L, n);
        for (int q = c0; q < c1; q++) {
            const int k0 = first[q - c0], nh = first[q - c0 + 1] - k0;
            tg_vec3 f = v3(0, 0, 0), t = v3(0, 0, 0);
            double *oxi = S->wxi + (size_t)q * 3 * TG_WALL_SLOTS;
            double *wf = S->wf ? S->wf + (size_t)q * 3 * TG_WALL_SLOTS : NULL;
            for (int h = 0; h < nh; h++) {
                const int k = k0 + h;
                const tg_vec3 fw = v3(L.f[0][k], L.f[1][k], L.f[2][k]);
                memcpy(oxi + 3 * h, L.xi + 3 * k, 3 * sizeof(double));
                if (wf) {
                    wf[3 * h] = fw.x; wf[3 * h + 1] = fw.y; wf[3 * h + 2] = fw.z;
                }
                f = v3_add(f, fw);
                t = v3_add(t, v3(L.t[0][k], L.t[1][k], L.t[2][k]));
                if (L.delta[k] / L.R[k] > *maxov)
                    *maxov = L.delta[k] / L.R[k];
            }
            /* the slots left empty */
            const size_t rest = 3 * (size_t)(TG_WALL_SLOTS - nh) * sizeof(double);
            memset(oxi + 3 * nh, 0, rest);
            if (wf)
                memset(wf + 3 * nh, 0, rest);
            double *w = S->wrec + 6 * (size_t)q;
            w[0] = f.x; w[1] = f.y; w[2] = f.z;
            w[3] = t.x; w[4] = t.y; w[5] = t.z;
        }
        total += n;
    }
    return total;
}


int tg_wallpass(tg_sim *sim, double *maxov)
{
    const int nn = sim->s.nnear;
    int contacts = 0;
    double m = 0.0;
    TG_PRAGMA(omp parallel if (nn > TG_OMP_MIN / 8) reduction(+ : contacts) reduction(max : m))
    {
        int u = 0, nu = 1;
#ifdef _OPENMP
        u = omp_get_thread_num();
        nu = omp_get_num_threads();
#endif
        double mu = 0.0;
        contacts += tg_wallpass_range(sim, (int)((long)nn * u / nu),
                                      (int)((long)nn * (u + 1) / nu), &mu);
        m = mu > m ? mu : m;
    }
    *maxov = m;
    return contacts;
}
