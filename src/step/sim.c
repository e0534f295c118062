/* sim.c: the simulation object and the step loop.
 *
 * One step (velocity Verlet with the NO_SQUISH rotation of body.c):
 *   kick(dt/2) -> drift(dt) -> sphere positions -> [rebuild] -> forces ->
 *   kick(dt/2)
 * Forces depend on the half-step velocities through damping, as in LAMMPS
 * and LIGGGHTS.
 */
#include "sim.h"
#include "contact.h"
#include "ranks.h"
#include "wallpass.h"
#include "core/hash.h"
#include "physics/shape.h"
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

tg_material tg_material_paper(void)
{
    tg_material m = {1e7, 0.35, 0.97, 0.3, 1760.0};
    return m;
}

tg_sim_params tg_sim_params_default(void)
{
    tg_sim_params p;
    memset(&p, 0, sizeof p);
    p.dt = 5e-5;
    p.gravity[2] = -9.81;
    p.skin = 0.0;
    p.threads = 0;
    p.no_pull = 1;
    return p;
}

tg_status tg_sim_create(const tg_sim_params *p, tg_sim **out, tg_error *err)
{
    *out = NULL;
    if (!(p->dt > 0.0)) {
        if (err) {
            err->code = TG_EINPUT;
            snprintf(err->msg, sizeof err->msg, "time step dt = %g must be > 0", p->dt);
        }
        return TG_EINPUT;
    }
    tg_sim *sim = calloc(1, sizeof *sim);
    if (!sim) {
        if (err) {
            err->code = TG_ENOMEM;
            snprintf(err->msg, sizeof err->msg, "out of memory");
        }
        return TG_ENOMEM;
    }
    sim->par = *p;
    sim->need_rebuild = 1;
    sim->mat1 = -1; /* the first step's rebuild sets it */
    tg_sim_tune(sim, p);
    *out = sim;
    return TG_OK;
}

static void free_pairs(tg_pairs *P)
{
    free(P->start); free(P->i); free(P->j); free(P->jpid); free(P->xi);
    free(P->touch); free(P->rstart); free(P->rlist);
}

int tg_sim_params_tune(tg_sim_params *p, const char *name, const char *value)
{
    if (!strcmp(name, "TG_SIMD")) {
        const int c = value && *value ? atoi(value) : -1;
        p->simd_cap = c >= 4 ? 4 : c >= 3 ? 3 : c >= 0 ? 1 : 0;
    } else if (!strcmp(name, "TG_BLOCK_PAIRS")) {
        p->block_pairs = value ? atoi(value) : 0;
    } else if (!strcmp(name, "TG_CUTS")) {
        p->cuts = value && !strcmp(value, "even") ? TG_CUTS_EVEN
                : value && !strcmp(value, "jitter") ? TG_CUTS_JITTER : TG_CUTS_PACE;
    } else if (!strcmp(name, "TG_LANES")) {
        p->scalar_advance = value && value[0] == '0';
    } else {
        return 0;
    }
    return 1;
}

void tg_sim_tune(tg_sim *sim, const tg_sim_params *p)
{
    sim->par.simd_cap = p->simd_cap;
    sim->par.block_pairs = p->block_pairs;
    sim->par.cuts = p->cuts;
    sim->par.scalar_advance = p->scalar_advance;
    const int level = tg_simd_level(), cap = p->simd_cap == 1 ? 0 : p->simd_cap;
    sim->simd = p->simd_cap && cap < level ? cap : level;
    sim->block = p->block_pairs >= 8 && p->block_pairs < TG_BLOCK ? p->block_pairs : TG_BLOCK;
    sim->cuts = p->cuts == TG_CUTS_EVEN || p->cuts == TG_CUTS_JITTER ? p->cuts : TG_CUTS_PACE;
    sim->lanes = !p->scalar_advance;
}

void tg_sim_free(tg_sim *sim)
{
    if (!sim)
        return;
    tg_bodies *B = &sim->b;
    free(B->id); free(B->shape); free(B->mat); free(B->mass); free(B->inertia); free(B->inv_mass); free(B->inv_inertia);
    free(B->pos); free(B->vel); free(B->q); free(B->angmom); free(B->force);
    free(B->torque); free(B->ghost); free(B->first); free(B->sph_of);
    tg_spheres *S = &sim->s;
    free(S->pid); free(S->body); free(S->local); free(S->mat); free(S->rad); free(S->mass);
    free(S->kin);
    free(S->nlist); free(S->wrec); free(S->x0); free(S->y0); free(S->z0);
    free(S->wkey); free(S->wxi); free(S->wf); free(S->near);
    free(S->okey); free(S->oxi);
    free_pairs(&sim->p);
    free_pairs(&sim->q);
    tg_late_free(&sim->late);
    tg_ranks_free(sim);
    sim->pold.jpid = NULL; /* borrowed from sched.rec (tg_grid_rebuild) */
    sim->pold.xi = NULL;
    free_pairs(&sim->pold);
    free(sim->sched.plo); free(sim->sched.bstart); free(sim->sched.order); free(sim->sched.defer);
    free(sim->sched.rec);
    free(sim->sched.sfirst);
    free(sim->g.head); free(sim->g.csph); free(sim->g.cellof); free(sim->g.perm); free(sim->g.bmap); free(sim->g.bperm);
    free(sim->g.scratch);
    for (int t = 0; t < sim->g.nbuf; t++)
        free(sim->g.buf[t]);
    free(sim->g.buf);
    free(sim->g.buf_cap);
    for (int w = 0; w < sim->nwalls; w++) {
        tg_wall_free(&sim->walls[w]);
    }
    free(sim->walls);
    for (int k = 0; k < sim->nshapes; k++)
        tg_shape_free(sim->shapes[k]);
    free(sim->shapes);
    free(sim);
}

int tg_sim_add_material(tg_sim *sim, const tg_material *m)
{
    if (sim->nmat >= TG_MAX_MAT)
        return -1;
    int k = sim->nmat++;
    sim->mat[k] = *m;
    for (int j = 0; j <= k; j++) {
        tg_pairconst_set(&sim->pc[k][j], &sim->mat[k], &sim->mat[j]);
        sim->pc[j][k] = sim->pc[k][j];
    }
    return k;
}

int tg_sim_add_shape(tg_sim *sim, tg_shape *shape)
{
    if (sim->nshapes == sim->shapes_cap) {
        int cap = sim->shapes_cap ? 2 * sim->shapes_cap : 8;
        tg_shape **ns = realloc(sim->shapes, (size_t)cap * sizeof *ns);
        if (!ns)
            return -1;
        sim->shapes = ns;
        sim->shapes_cap = cap;
    }
    sim->shapes[sim->nshapes] = shape;
    for (int k = 0; k < shape->n; k++)
        if (shape->rad[k] > sim->rmax)
            sim->rmax = shape->rad[k];
    return sim->nshapes++;
}

/* Body b's world-frame angular momentum for world-frame angular velocity
 * omega, m its rotation matrix: L = R I R^T omega. */
static void set_angmom(tg_bodies *B, int b, tg_mat3 m, const double omega[3])
{
    const tg_vec3 wb = mat3_tmul(m, v3(omega[0], omega[1], omega[2])), I = B->inertia[b];
    B->angmom[b] = mat3_mul(m, v3(wb.x * I.x, wb.y * I.y, wb.z * I.z));
}

int64_t tg_sim_add_body(tg_sim *sim, int shape, int material, const double pos[3],
                        const double q[4], const double vel[3], const double omega[3])
{
    if (shape < 0 || shape >= sim->nshapes || material < 0 || material >= sim->nmat)
        return -1;
    const tg_shape *sh = sim->shapes[shape];
    tg_bodies *B = &sim->b;
    tg_spheres *S = &sim->s;
    if (tg_body_reserve(B, B->n + 1) || tg_spheres_reserve(S, S->n + sh->n))
        return -1;
    int b = B->n;
    B->id[b] = sim->next_bid++;
    B->shape[b] = shape;
    B->mat[b] = material;
    /* the cluster's mass follows its material's density */
    double scale = sim->mat[material].density / sh->density;
    B->mass[b] = sh->mass * scale;
    B->inertia[b] = v3(sh->inertia[0] * scale, sh->inertia[1] * scale, sh->inertia[2] * scale);
    tg_body_derive(B, b);
    B->pos[b] = v3(pos[0], pos[1], pos[2]);
    B->vel[b] = v3(vel[0], vel[1], vel[2]);
    tg_quat qq = {q[0], q[1], q[2], q[3]};
    B->q[b] = quat_normalize(qq);
    const tg_mat3 m = quat_mat3(B->q[b]);
    set_angmom(B, b, m, omega);
    B->force[b] = v3(0, 0, 0);
    B->torque[b] = v3(0, 0, 0);
    B->ghost[b] = 0;
    B->n++;
    tg_vec3 w = v3(omega[0], omega[1], omega[2]);
    for (int k = 0; k < sh->n; k++) {
        int s = S->n++;
        /* world positions right away, so the body is seen by insertion and
         * measurements before the next step */
        S->kin[s] = tg_body_sphere_kin(B->pos[b], B->vel[b], w, tg_body_sphere_offset(sh, m, k));
        S->x0[s] = S->kin[s].x; S->y0[s] = S->kin[s].y; S->z0[s] = S->kin[s].z;
        S->pid[s] = sim->next_pid++;
        S->body[s] = b;
        S->local[s] = k;
        S->mat[s] = material;
        S->rad[s] = sh->rad[k];
        S->mass[s] = B->mass[b];
        S->near[s] = -1; /* no wall history, and no wall contact before the rebuild */
    }
    const tg_rigid r = tg_sim_rigid(sim);
    if (tg_body_map_last(&r, S->n - sh->n))
        return -1;
    /* A new body feels only gravity until the next force evaluation, as in
     * LAMMPS; the forces of the others stay valid. */
    sim->need_rebuild = 1;
    /* The next step's first half runs before that rebuild, whose
     * tg_contact_prepare says again whether every body is one sphere at its
     * centre (tau); until then the general way, which gives such bodies the
     * same bits, and a cluster added to a bed of spheres its own rotation
     * and spheres, not a sphere's (tests/test_torque_free.c, (d)). */
    sim->tau = 0;
    return B->id[b];
}

/* Room for one wall more: the new last entry, not yet counted; NULL if the
 * table is full or memory ran out. */
static tg_wall *new_wall(tg_sim *sim, int material)
{
    if (sim->nwalls >= 255 || material < 0 || material >= sim->nmat)
        return NULL;
    tg_wall *nw = realloc(sim->walls, (size_t)(sim->nwalls + 1) * sizeof *nw);
    if (!nw)
        return NULL;
    sim->walls = nw;
    return &nw[sim->nwalls];
}

int tg_sim_add_plane(tg_sim *sim, const double point[3], const double normal[3], int material)
{
    tg_wall *w = new_wall(sim, material);
    if (!w || tg_wall_plane(w, point, normal, material))
        return -1;
    sim->need_rebuild = 1;
    return sim->nwalls++;
}

int tg_sim_add_profile(tg_sim *sim, int npts, const double *r, const double *z, int material)
{
    tg_wall *w = new_wall(sim, material);
    if (!w || tg_wall_profile(w, npts, r, z, material))
        return -1;
    sim->need_rebuild = 1;
    return sim->nwalls++;
}

void tg_sim_wall_enable(tg_sim *sim, int wall, int on)
{
    if (wall >= 0 && wall < sim->nwalls) {
        sim->walls[wall].enabled = on != 0;
        sim->need_rebuild = 1; /* the near-wall marks must be redone */
    }
}

void tg_sim_request_rebuild(tg_sim *sim) { sim->need_rebuild = 1; }

int tg_sim_record_wall_forces(tg_sim *sim)
{
    tg_spheres *S = &sim->s;
    if (S->wf)
        return 0;
    size_t n = (size_t)(S->hist_cap > 0 ? S->hist_cap : 1) * 3 * TG_WALL_SLOTS;
    S->wf = calloc(n, sizeof *S->wf);
    return S->wf ? 0 : -1;
}

void tg_sim_remove_body(tg_sim *sim, int index)
{
    /* mass 0 marks it; the rebuild drops its spheres and compacts */
    sim->b.mass[index] = 0.0;
    sim->need_rebuild = 1;
}

static tg_status no_memory(tg_error *err, const char *what)
{
    if (err) {
        err->code = TG_ENOMEM;
        snprintf(err->msg, sizeof err->msg, "out of memory %s", what);
    }
    return TG_ENOMEM;
}

/* Another rank found a body whose state is not finite. */
static tg_status blow_up_elsewhere(const tg_sim *sim, tg_error *err)
{
    if (err) {
        err->code = TG_EHEALTH;
        snprintf(err->msg, sizeof err->msg,
                 "numerical blow-up: a cluster of another rank has a non-finite position, "
                 "velocity or angular momentum at t = %.6f s (step %ld)", sim->t, sim->step);
    }
    return TG_EHEALTH;
}

static tg_status blow_up(const tg_sim *sim, int bad, tg_error *err)
{
    if (err) {
        err->code = TG_EHEALTH;
        snprintf(err->msg, sizeof err->msg,
                 "numerical blow-up: cluster %lld has a non-finite position, velocity or "
                 "angular momentum at t = %.6f s (step %ld)",
                 (long long)sim->b.id[bad], sim->t, sim->step);
    }
    return TG_EHEALTH;
}

int tg_sim_rebuild(tg_sim *sim)
{
    const double t0 = tg_now(), hist0 = sim->prof[TG_PROF_HISTORY];
    tg_sched *K = &sim->sched;
    /* the rebuild takes the records' memory for the old springs: the
     * records' layout is gone, and tg_contact_forces aborts until
     * tg_contact_prepare makes it again */
    /* on ranks: the bodies go where they belong first, and the grid is the
     * whole bed's (ranks.h) */
    double box[6];
    long nbox = 0;
    if (sim->ranks && tg_ranks_exchange(sim, box, &nbox))
        return -1;
    K->rpt = NULL;
    K->np = -1;
    const tg_grid_io io = {tg_sim_rigid(sim), &sim->p, &sim->q, &sim->pold, &sim->late, &sim->g,
                           &K->rec, &K->cap_rec, sim->par.skin, sim->rmax, sim->cuts,
                           sim->step, &sim->prof[TG_PROF_HISTORY], sim->pold_ready,
                           sim->ranks ? box : NULL, nbox};
    sim->pold_ready = 0;
    if (tg_grid_rebuild(&io) ||
        tg_wall_mark_near(&sim->s, sim->walls, sim->nwalls, sim->par.skin) ||
        tg_contact_prepare(sim) || (sim->ranks && tg_ranks_after_rebuild(sim)))
        return -1;
    sim->rebuilds++;
    sim->need_rebuild = 0;
    sim->prof[TG_PROF_NEIGH] += tg_now() - t0 - (sim->prof[TG_PROF_HISTORY] - hist0);
    return 0;
}

int tg_sim_use_ranks(tg_sim *sim, tg_comm *comm)
{
    if (tg_ranks_use(sim, comm))
        return -1;
    /* with the list kept, every rank's force pass needs its schedule (and
     * the whole bed's answer of tg_contact_prepare) */
    return !sim->need_rebuild && tg_contact_prepare(sim) ? -1 : 0;
}

int tg_sim_gather(tg_sim *sim)
{
    const int moved = tg_ranks_gather(sim);
    return moved < 0 || (moved > 0 && tg_contact_prepare(sim)) ? -1 : 0;
}

/* The contact forces of the current state, summed onto the bodies, after a
 * rebuild if one is due: the walls, then the pairs (with the sums). */
static tg_status forces(tg_sim *sim, int moved, tg_error *err)
{
    if (sim->need_rebuild || moved) {
        if (tg_sim_rebuild(sim)) {
            if (err) {
                err->code = TG_ENOMEM;
                snprintf(err->msg, sizeof err->msg, "out of memory in the neighbour rebuild");
            }
            return TG_ENOMEM;
        }
    } else if (tg_contact_stale(sim) && tg_contact_prepare(sim)) {
        /* the thread count changed: the force pass's split is made again */
        if (err) {
            err->code = TG_ENOMEM;
            snprintf(err->msg, sizeof err->msg, "out of memory in the force pass's schedule");
        }
        return TG_ENOMEM;
    }
    double t0 = tg_now(), wmax = 0.0;
    sim->wall_contacts = tg_wallpass(sim, &wmax);
    sim->prof[TG_PROF_WALLS] += tg_now() - t0;
    if (tg_contact_forces(sim) == TG_CONTACT_OOM) {
        if (err) {
            err->code = TG_ENOMEM;
            snprintf(err->msg, sizeof err->msg, "out of memory in the force pass's late contacts");
        }
        return TG_ENOMEM;
    }
    sim->max_overlap = wmax > sim->max_overlap ? wmax : sim->max_overlap;
    return TG_OK;
}

tg_status tg_sim_step(tg_sim *sim, long nsteps, tg_error *err)
{
#ifdef _OPENMP
    if (sim->par.threads > 0)
        omp_set_num_threads(sim->par.threads);
#endif
    if (!(sim->par.skin > 0.0))
        sim->par.skin = 0.2 * (sim->rmax > 0 ? sim->rmax : 1.0);
    tg_status st;
    if (!sim->forces_valid) {
        const tg_rigid r = tg_sim_rigid(sim);
        tg_body_place_spheres(&r);
        int moved = tg_grid_needs_rebuild(&sim->s, sim->par.skin);
        if (sim->ranks)
            moved = tg_ranks_any(sim, moved || sim->need_rebuild);
        if ((st = forces(sim, moved, err)) != TG_OK)
            return st;
        sim->forces_valid = 1;
    }
    const double dt = sim->par.dt;
    const tg_rigid r = tg_sim_rigid(sim);
    for (long k = 0; k < nsteps; k++) {
        /* the first half step, the forces (a rebuild if a sphere moved far
         * enough), the second half step */
        double t0 = tg_now();
        tg_body_par bp = tg_sim_body_par(sim);
        int moved = tg_body_advance(&r, &bp, dt, &sim->advanced_scalar);
        sim->prof[TG_PROF_INTEGRATE] += tg_now() - t0;
        if (sim->ranks) { /* the ghosts' state; a rebuild if any rank needs one */
            moved |= sim->need_rebuild;
            if (tg_ranks_refresh(sim, &moved))
                return no_memory(err, "exchanging the ghosts' state");
        }
        if ((st = forces(sim, moved, err)) != TG_OK)
            return st;
        t0 = tg_now();
        bp = tg_sim_body_par(sim);
        int bad = tg_body_kick(&sim->b, &bp, 0.5 * dt);
        sim->prof[TG_PROF_INTEGRATE] += tg_now() - t0;
        sim->step++;
        sim->t = sim->step * dt;
        if (sim->ranks && tg_ranks_any(sim, bad < sim->b.n) && bad >= sim->b.n)
            return blow_up_elsewhere(sim, err);
        if (bad < sim->b.n)
            return blow_up(sim, bad, err);
    }
    return TG_OK;
}

double tg_sim_time(const tg_sim *sim) { return sim->t; }
int tg_sim_body_count(const tg_sim *sim) { return sim->b.n; }

void tg_sim_body_get(const tg_sim *sim, int b, tg_body_state *o)
{
    const tg_bodies *B = &sim->b;
    o->id = B->id[b];
    o->shape = B->shape[b];
    tg_vec3 w = tg_body_omega(&sim->b, b);
    double v[5][3] = {{B->pos[b].x, B->pos[b].y, B->pos[b].z},
                      {B->vel[b].x, B->vel[b].y, B->vel[b].z},
                      {w.x, w.y, w.z},
                      {B->angmom[b].x, B->angmom[b].y, B->angmom[b].z},
                      {B->force[b].x, B->force[b].y, B->force[b].z}};
    memcpy(o->pos, v[0], sizeof o->pos);
    memcpy(o->vel, v[1], sizeof o->vel);
    memcpy(o->omega, v[2], sizeof o->omega);
    memcpy(o->angmom, v[3], sizeof o->angmom);
    memcpy(o->force, v[4], sizeof o->force);
    o->torque[0] = B->torque[b].x;
    o->torque[1] = B->torque[b].y;
    o->torque[2] = B->torque[b].z;
    o->q[0] = B->q[b].w; o->q[1] = B->q[b].x; o->q[2] = B->q[b].y; o->q[3] = B->q[b].z;
}

void tg_sim_body_set_velocity(tg_sim *sim, int b, const double vel[3], const double omega[3])
{
    tg_bodies *B = &sim->b;
    B->vel[b] = v3(vel[0], vel[1], vel[2]);
    set_angmom(B, b, quat_mat3(B->q[b]), omega);
}

void tg_sim_get_stats(const tg_sim *sim, tg_sim_stats *o)
{
    o->steps = sim->step;
    o->rebuilds = sim->rebuilds;
    o->contacts = sim->contacts;
    o->wall_contacts = sim->wall_contacts;
    o->max_overlap = sim->max_overlap;
    double ke = 0.0;
    for (int b = 0; b < sim->b.n; b++) {
        tg_vec3 v = sim->b.vel[b], w = tg_body_omega(&sim->b, b);
        ke += 0.5 * sim->b.mass[b] * v3_dot(v, v) + 0.5 * v3_dot(sim->b.angmom[b], w);
    }
    o->kinetic_energy = ke;
}

uint64_t tg_sim_state_hash(const tg_sim *sim)
{
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    const tg_pairs *P = &sim->p;
    size_t nb = (size_t)B->n, ns = (size_t)S->n, np = (size_t)P->n;
    uint64_t h = TG_FNV_START;
    h = tg_fnv1a(h, &sim->t, sizeof sim->t);
    h = tg_fnv1a(h, B->id, nb * sizeof *B->id);
    h = tg_fnv1a(h, B->pos, nb * sizeof *B->pos);
    h = tg_fnv1a(h, B->vel, nb * sizeof *B->vel);
    h = tg_fnv1a(h, B->q, nb * sizeof *B->q);
    h = tg_fnv1a(h, B->angmom, nb * sizeof *B->angmom);
    h = tg_fnv1a(h, B->force, nb * sizeof *B->force);
    h = tg_fnv1a(h, B->torque, nb * sizeof *B->torque);
    h = tg_fnv1a(h, S->pid, ns * sizeof *S->pid);
    size_t nn = (size_t)S->nnear;
    h = tg_fnv1a(h, S->nlist, nn * sizeof *S->nlist);
    h = tg_fnv1a(h, S->wkey, nn * TG_WALL_SLOTS * sizeof *S->wkey);
    h = tg_fnv1a(h, S->wxi, nn * 3 * TG_WALL_SLOTS * sizeof *S->wxi);
    if (np) {
        h = tg_fnv1a(h, P->jpid, np * sizeof *P->jpid);
        h = tg_fnv1a(h, P->xi, 3 * np * sizeof *P->xi);
    }
    /* the part apart and its late contacts' springs (tg_late) */
    const tg_pairs *Q = &sim->q;
    if (Q->n > 0)
        h = tg_fnv1a(h, Q->jpid, (size_t)Q->n * sizeof *Q->jpid);
    for (int q = 0; q < Q->n && sim->late.n > 0; q++) {
        const double *xi = tg_late_xi(&sim->late, q);
        if (xi) {
            h = tg_fnv1a(h, &q, sizeof q);
            h = tg_fnv1a(h, xi, 3 * sizeof *xi);
        }
    }
    return h;
}

int tg_sim_get_profile(const tg_sim *sim, double *seconds, const char **names, int max)
{
    static const char *nm[TG_PROF_N] = {"contact forces (pairs)", "wall contacts",
                                         "neighbour build", "history carry-over",
                                         "force sums and integration"};
    int n = max < TG_PROF_N ? max : TG_PROF_N;
    for (int k = 0; k < n; k++) {
        seconds[k] = sim->prof[k];
        names[k] = nm[k];
    }
    return n;
}

const char *tg_sim_simd_name(const tg_sim *sim)
{
    return sim->simd >= 4 ? "x86-64-v4" : sim->simd >= 3 ? "x86-64-v3" : "baseline";
}

void tg_sim_wall_forces(const tg_sim *sim, double *out)
{
    const tg_spheres *S = &sim->s;
    memset(out, 0, 3 * (size_t)sim->nwalls * sizeof *out);
    if (!S->wf)
        return;
    /* in sphere order (the near list is ascending): a fixed-order sum */
    for (int q = 0; q < S->nnear; q++)
        for (int k = 0; k < TG_WALL_SLOTS; k++) {
            int32_t key = S->wkey[(size_t)q * TG_WALL_SLOTS + k];
            if (key < 0)
                continue;
            const double *f = S->wf + ((size_t)q * TG_WALL_SLOTS + k) * 3;
            for (int d = 0; d < 3; d++)
                out[3 * (key / 256) + d] -= f[d]; /* the wall feels the opposite */
        }
}
