/* bed.c: measurements of the settled bed.
 *
 * Height: the bed's cross-section is cut into square bins about one cluster
 * across; the height is the median over the bins of the highest sphere top
 * in each, so a few clusters lying on top do not count as the surface.
 * Packing fraction: the fraction of a regular lattice of probe points that
 * lies inside some sphere, in a cylinder kept three element diameters clear
 * of the cylinder wall, the cone and the surface.
 */
#include "bed.h"
#include "core/comm.h"
#include "step/ranks.h"
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double tg_bed_height(const tg_run *run)
{
    const tg_spheres *S = &run->sim->s;
    double bin = 2.0 * run->bound;
    int nb = (int)(2.0 * run->R / bin) + 1;
    double *top = malloc((size_t)nb * nb * sizeof *top);
    if (!top)
        return NAN;
    for (int k = 0; k < nb * nb; k++)
        top[k] = -1.0;
    for (int i = 0; i < S->n; i++) {
        int bx = (int)((S->kin[i].x + run->R) / bin), by = (int)((S->kin[i].y + run->R) / bin);
        if (bx < 0 || by < 0 || bx >= nb || by >= nb)
            continue;
        double t = S->kin[i].z + S->rad[i];
        if (t > top[by * nb + bx])
            top[by * nb + bx] = t;
    }
    /* the whole bed's (exact: a maximum) */
    tg_comm_max(tg_ranks_comm(run->sim), top, nb * nb);
    int m = 0;
    for (int k = 0; k < nb * nb; k++)
        if (top[k] >= 0.0)
            top[m++] = top[k];
    double h = 0.0;
    if (m > 0) {
        qsort(top, (size_t)m, sizeof *top, cmp_double);
        h = m % 2 ? top[m / 2] : 0.5 * (top[m / 2 - 1] + top[m / 2]);
    }
    free(top);
    return h;
}

static int inside_any(const tg_sim *sim, double px, double py, double pz)
{
    const tg_grid *G = &sim->g;
    const tg_spheres *S = &sim->s;
    int c[3];
    double p[3] = {px, py, pz};
    for (int d = 0; d < 3; d++) {
        c[d] = (int)((p[d] - G->lo[d]) / G->cell);
        if (c[d] < 0) c[d] = 0;
        if (c[d] >= G->dim[d]) c[d] = G->dim[d] - 1;
    }
    for (int z = c[2] - 1; z <= c[2] + 1; z++)
        for (int y = c[1] - 1; y <= c[1] + 1; y++)
            for (int x = c[0] - 1; x <= c[0] + 1; x++) {
                if (x < 0 || y < 0 || z < 0 || x >= G->dim[0] || y >= G->dim[1] || z >= G->dim[2])
                    continue;
                int cell = (z * G->dim[1] + y) * G->dim[0] + x;
                for (int q = G->head[cell]; q < G->head[cell + 1]; q++) {
                    int j = G->csph[q];
                    double dx = S->kin[j].x - px, dy = S->kin[j].y - py, dz = S->kin[j].z - pz;
                    if (dx * dx + dy * dy + dz * dz < S->rad[j] * S->rad[j])
                        return 1;
                }
            }
    return 0;
}

double tg_bed_packing(const tg_run *run, double height)
{
    tg_sim *sim = run->sim;
    /* the cell lists must hold every sphere (on ranks, each rank's those
     * it holds, in one grid: a probe is inside if it is on some rank) */
    if (tg_ranks_sphere_count(sim) == 0 || tg_sim_rebuild(sim))
        return NAN;
    double m = 6.0 * sim->rmax;
    double rp = run->R - m, z0 = run->z_cone + m, z1 = height - m;
    if (rp <= 0.0 || z1 <= z0)
        return NAN;
    /* about 64^3 probe points in the bounding box of the probe cylinder */
    double h = cbrt(4.0 * rp * rp * (z1 - z0) / 262144.0);
    long all = 0;
    for (double z = z0 + 0.5 * h; z < z1; z += h)
        for (double y = -rp + 0.5 * h; y < rp; y += h)
            for (double x = -rp + 0.5 * h; x < rp; x += h)
                all += x * x + y * y <= rp * rp;
    int64_t *hit = calloc((size_t)all + 1, sizeof *hit);
    if (!hit)
        return NAN;
    long k = 0;
    for (double z = z0 + 0.5 * h; z < z1; z += h)
        for (double y = -rp + 0.5 * h; y < rp; y += h)
            for (double x = -rp + 0.5 * h; x < rp; x += h)
                if (x * x + y * y <= rp * rp)
                    hit[k++] = inside_any(sim, x, y, z);
    tg_comm_max_long(tg_ranks_comm(sim), hit, (int)all);
    long in = 0;
    for (long q = 0; q < all; q++)
        in += hit[q] != 0;
    free(hit);
    return all ? (double)in / (double)all : NAN;
}

tg_status tg_bed_entangle(tg_run *run, tg_entangle_stats *out, tg_error *err)
{
    const tg_sim *sim = run->sim;
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    double t0 = tg_now();
    if (run->ent_step != sim->step) {
        size_t nb = (size_t)B->n, ns = (size_t)S->n;
        size_t c1 = run->ent_cap, c2 = run->ent_cap, c3 = run->ent_cap, c4 = run->ent_cap;
        if (tg_grow((void **)&run->ent_count, &c1, nb, sizeof *run->ent_count) ||
            tg_grow((void **)&run->ent_first, &c2, nb, sizeof *run->ent_first) ||
            tg_grow((void **)&run->ent_shape_of, &c3, nb, sizeof *run->ent_shape_of) ||
            tg_grow((void **)&run->ent_body, &c4, nb, sizeof *run->ent_body) ||
            tg_grow((void **)&run->ent_res, &run->ent_cap, nb, sizeof *run->ent_res) ||
            tg_grow((void **)&run->ent_x, &run->ent_xcap, 3 * ns, sizeof *run->ent_x))
            return tg_error_set(err, TG_ENOMEM, "out of memory");
        /* the present bodies' sphere centres, each body's in local order */
        int nc = 0, at = 0;
        for (int b = 0; b < B->n; b++) {
            if (B->mass[b] <= 0.0)
                continue; /* removed, gone at the next rebuild */
            int ns_b = sim->shapes[B->shape[b]]->n;
            run->ent_body[nc] = b;
            run->ent_first[nc] = at;
            run->ent_shape_of[nc] = run->cl[B->id[b]].shape;
            for (int k = 0; k < ns_b; k++, at++) {
                const tg_sphkin *q = &S->kin[B->sph_of[B->first[b] + k]];
                run->ent_x[3 * at] = q->x;
                run->ent_x[3 * at + 1] = q->y;
                run->ent_x[3 * at + 2] = q->z;
            }
            nc++;
        }
        tg_ent_bed bed = {nc, run->ent_shape_of, run->ent_first, run->ent_x};
        tg_status st = tg_ent_count(run->ent_shape, &bed, run->ent_count, &run->ent_work, err);
        if (st != TG_OK)
            return st;
        run->ent_n = nc;
        run->ent_step = sim->step;
    }
    if (out) {
        for (int c = 0; c < run->ent_n; c++)
            run->ent_res[c] = B->pos[run->ent_body[c]].z > 0.0;
        tg_ent_summarise(run->ent_n, run->ent_count, run->ent_res, out);
    }
    run->ent_time += tg_now() - t0;
    return TG_OK;
}
