/* run.c: the paper's protocol (SPEC §1.7) on top of the engine.
 *
 *  fill       shutter closed; batches of clusters inserted every fill.interval
 *             in a region at the top (mode top) or at drop_height above the
 *             highest sphere (mode follow), until count are in;
 *  settle     until every cluster has been slower than rest_speed for
 *             hold_time (speed = |v| + |omega| * bounding radius), or max_time;
 *  discharge  shutter opened; ends at end_time, when the bed is empty,
 *             when nothing has left for arch_time (an arch), or max_time
 *             after opening.
 * Clusters whose centre of mass falls remove_depth below the outlet plane
 * are removed. Geometry: z = 0 at the outlet plane, the vessel's axis on z.
 */
#include "run.h"
#include "bed.h"
#include "insert.h"
#include "core/comm.h"
#include "step/ranks.h"
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *tg_phase_name(tg_phase p)
{
    static const char *names[] = {"fill", "settle", "discharge", "done"};
    return p <= TG_PHASE_DONE ? names[p] : "?";
}


tg_status tg_run_create(const tg_case *c, const char *outdir, tg_run **out, tg_error *err)
{
    *out = NULL;
    tg_run *run = calloc(1, sizeof *run);
    if (!run) {
        err->code = TG_ENOMEM;
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return TG_ENOMEM;
    }
    run->c = *c;
    snprintf(run->outdir, sizeof run->outdir, "%s", outdir ? outdir : "");
    run->cl = calloc((size_t)c->count, sizeof *run->cl);
    run->ent_settled = malloc((size_t)c->count * sizeof *run->ent_settled);
    run->ent_step = -1;
    tg_sim_params p = tg_sim_params_default();
    p.dt = c->dt;
    p.skin = c->skin_factor * c->radius;
    p.threads = c->threads;
    tg_status st = run->cl && run->ent_settled ? tg_sim_create(&p, &run->sim, err)
                                               : tg_error_set(err, TG_ENOMEM, "out of memory");
    if (st != TG_OK) {
        free(run->cl);
        free(run->ent_settled);
        free(run);
        return st;
    }
    for (int i = 0; i < c->count; i++)
        run->ent_settled[i] = -1;
    tg_sim *sim = run->sim;
    tg_material wm = c->wall;
    wm.density = c->particle.density;
    run->mat_p = tg_sim_add_material(sim, &c->particle);
    run->mat_w = tg_sim_add_material(sim, &wm);
    for (int k = 0; k < c->nshapes; k++) {
        tg_shape *s;
        if ((st = tg_shape_create(c->shape[k], c->radius, c->particle.density, &s, err)) != TG_OK) {
            tg_run_free(run);
            return st;
        }
        if (s->bound_radius > run->bound)
            run->bound = s->bound_radius;
        st = tg_ent_shape_make(s, &run->ent_shape[k], err);
        run->shape_id[k] = tg_sim_add_shape(sim, s);
        if (st != TG_OK) {
            tg_run_free(run);
            return st;
        }
    }
    /* the vessel: shutter, cone, cylinder as one profile, so the corner
     * between shutter and cone is one wall's concave vertex */
    run->R = 0.5 * c->bed_diameter;
    run->r_out = 0.5 * c->outlet_diameter;
    run->tan_cone = tan(c->cone_angle_deg * M_PI / 180.0);
    run->z_cone = (run->R - run->r_out) * run->tan_cone;
    run->z_top = run->z_cone + c->bed_height;
    double pr[4] = {0.0, run->r_out, run->R, run->R};
    double pz[4] = {0.0, 0.0, run->z_cone, run->z_top};
    run->vessel = tg_sim_add_profile(sim, 4, pr, pz, run->mat_w);
    tg_rng_seed(run->rng, (uint64_t)c->seed);
    run->phase = TG_PHASE_FILL;
    run->rest_since = -1.0;
    run->t_fill_end = run->t_open = run->t_last_exit = -1.0;
    run->next_batch = 0.0;
    run->next_output = 0.0;
    run->end_reason = "";
    run->settle_end = "";
    *out = run;
    return TG_OK;
}

void tg_run_free(tg_run *run)
{
    if (!run)
        return;
    if (run->ts) /* the time series that io/output.c opened */
        fclose(run->ts);
    tg_sim_free(run->sim);
    free(run->cl);
    for (int k = 0; k < TG_MAX_SHAPES; k++)
        tg_ent_shape_free(&run->ent_shape[k]);
    tg_ent_work_free(&run->ent_work);
    free(run->ent_count);
    free(run->ent_first);
    free(run->ent_shape_of);
    free(run->ent_body);
    free(run->ent_res);
    free(run->ent_x);
    free(run->ent_settled);
    free(run->ev);
    free(run);
}

tg_sim *tg_run_sim(tg_run *run) { return run->sim; }
void tg_run_set_stop_flag(tg_run *run, volatile sig_atomic_t *flag) { run->stop = flag; }
int tg_run_interrupted(const tg_run *run) { return run->interrupted; }
void tg_run_set_threads(tg_run *run, int threads) { run->sim->par.threads = threads; }

void tg_run_set_log(tg_run *run, tg_log_fn fn, void *user, double every)
{
    run->log = fn;
    run->log_user = user;
    run->log_every = every;
}

void tg_run_log(const tg_run *run, tg_log_kind kind, const char *fmt, ...)
{
    if (!run->log)
        return;
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    run->log(run->log_user, kind, line);
}


tg_phase tg_run_phase(const tg_run *run) { return run->phase; }

void tg_run_get_counts(const tg_run *run, tg_run_counts *o)
{
    memset(o, 0, sizeof *o);
    const tg_bodies *B = &run->sim->b;
    for (int b = 0; b < B->n; b++) {
        if (B->mass[b] <= 0.0)
            continue; /* removed, gone at the next rebuild */
        double m = run->cl[B->id[b]].mass;
        if (B->pos[b].z > 0.0) {
            o->resident++;
            o->resident_mass += m;
        } else {
            o->falling++;
            o->falling_mass += m;
        }
    }
    o->inserted = run->inserted;
    o->inserted_mass = run->inserted_mass;
    o->removed = run->removed;
    o->removed_mass = run->removed_mass;
    o->discharged = run->discharged;
    o->discharged_mass = run->discharged_mass;
    o->t_open = run->t_open;
    o->arched = run->arched;
    o->max_overlap_fill = run->max_overlap_fill;
    o->bed_height = run->bed_height;
    o->packing_fraction = run->packing_fraction;
}

/* The highest sphere top of the whole bed (on ranks, a ghost's is its
 * owner's too: the maximum is the same). */
static double highest_top(const tg_run *run)
{
    const tg_spheres *S = &run->sim->s;
    double top = 0.0;
    for (int i = 0; i < S->n; i++)
        if (S->kin[i].z + S->rad[i] > top)
            top = S->kin[i].z + S->rad[i];
    tg_comm_max(tg_ranks_comm(run->sim), &top, 1);
    return top;
}

static void fill_batch(tg_run *run)
{
    const tg_case *c = &run->c;
    double z_lo, z_hi;
    if (c->fill_follow) {
        z_lo = highest_top(run) + c->drop_height;
        z_hi = z_lo + c->region_height;
        if (z_hi > run->z_top) {
            z_hi = run->z_top;
            z_lo = z_hi - c->region_height;
        }
    } else {
        z_hi = run->z_top;
        z_lo = z_hi - c->region_height;
    }
    if (z_lo < 0.0)
        z_lo = 0.0;
    char why[512];
    int want = c->batch > 0 ? c->batch : 0;
    int placed = tg_insert_batch(run, want, z_lo, z_hi, why, sizeof why);
    /* With batch = 0 a batch is "as many as fit": falling short is normal.
     * A stated batch that does not fit is reported. */
    if (why[0] && (c->batch > 0 || placed == 0))
        tg_run_log(run, TG_LOG_NOTE, "t = %.3f s: %s", run->sim->t, why);
}

/* Largest cluster speed, |v| + |omega| r_bound, over the whole bed (a
 * ghost's state may be older than its owner's: owners only). */
double tg_run_max_speed(const tg_run *run)
{
    const tg_bodies *B = &run->sim->b;
    double vmax = 0.0;
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b])
            continue;
        const tg_shape *sh = run->sim->shapes[B->shape[b]];
        tg_vec3 w = tg_body_omega(B, b);
        double v = v3_norm(B->vel[b]) + v3_norm(w) * sh->bound_radius;
        if (v > vmax)
            vmax = v;
    }
    tg_comm_max(tg_ranks_comm(run->sim), &vmax, 1);
    return vmax;
}

static tg_status open_outlet(tg_run *run, tg_error *err)
{
    tg_sim *sim = run->sim;
    run->bed_height = tg_bed_height(run);
    run->packing_fraction = tg_bed_packing(run, run->bed_height);
    /* the measures of every cluster from here: on rank 0, of the whole bed */
    if (tg_sim_gather(sim))
        return tg_error_set(err, TG_ENOMEM, "out of memory gathering the bed to rank 0");
    tg_status st = tg_bed_entangle(run, NULL, err);
    if (st != TG_OK)
        return st;
    for (int c = 0; c < run->ent_n; c++)
        run->ent_settled[sim->b.id[run->ent_body[c]]] = run->ent_count[c];
    const tg_bodies *B = &sim->b;
    run->settled_count = B->n;
    for (int b = 0; b < B->n; b++) {
        tg_cluster_rec *cr = &run->cl[B->id[b]];
        cr->settled[0] = B->pos[b].x;
        cr->settled[1] = B->pos[b].y;
        cr->settled[2] = B->pos[b].z;
        int L = (int)(B->pos[b].z / run->bed_height * run->c.layers);
        cr->layer = L < 0 ? 0 : (L >= run->c.layers ? run->c.layers - 1 : L);
    }
    /* the shutter is segment 0 of the vessel profile: drop it, the outlet's
     * rim becomes a free edge */
    sim->walls[run->vessel].first_seg = 1;
    run->t_open = sim->t;
    run->t_last_exit = sim->t;
    run->phase = TG_PHASE_DISCHARGE;
    run->just_opened = 1;
    return TG_OK;
}

/* A cluster's exit or removal in a step. */
typedef struct tg_event {
    int64_t key, id;   /* its place in the bed's order, its id */
    int32_t exits, removed;
    int32_t b, pad;    /* its index on the rank that holds it */
} tg_event;

static int by_event_key(const void *a, const void *b)
{
    const int64_t x = ((const tg_event *)a)->key, y = ((const tg_event *)b)->key;
    return (x > y) - (x < y);
}

/* Exits and removals after a step, counted in the bed's order: each rank
 * finds its own clusters', every rank takes them all in that order (so
 * the sums of mass are one process's), and each removes those it holds. */
static tg_status account(tg_run *run, tg_error *err)
{
    tg_sim *sim = run->sim;
    const tg_bodies *B = &sim->b;
    int n = 0;
    int64_t cur[2];
    tg_ranks_key_cursor(sim, cur);
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b])
            continue;
        const int64_t key = tg_ranks_next_key(sim, b, cur);
        if (B->mass[b] <= 0.0)
            continue;
        const tg_cluster_rec *cr = &run->cl[B->id[b]];
        const double z = B->pos[b].z;
        const int exits = z <= 0.0 && cr->exit_time < 0.0 && run->phase == TG_PHASE_DISCHARGE;
        const int removed = z < -run->c.remove_depth;
        if (!exits && !removed)
            continue;
        if (tg_grow(&run->ev, &run->ev_cap, (size_t)n + 1, sizeof(tg_event)))
            return tg_error_set(err, TG_ENOMEM, "out of memory");
        ((tg_event *)run->ev)[n++] = (tg_event){key, B->id[b], exits, removed, b, 0};
    }
    int64_t any = n;
    tg_comm_max_long(tg_ranks_comm(sim), &any, 1);
    if (!any)
        return TG_OK;
    const unsigned char *all;
    size_t bytes;
    if (tg_ranks_allgather(sim, run->ev, (size_t)n * sizeof(tg_event), &all, &bytes))
        return tg_error_set(err, TG_ENOMEM, "out of memory exchanging the exits");
    const size_t m = bytes / sizeof(tg_event);
    tg_event *e = malloc((m + 1) * sizeof *e);
    if (!e)
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    memcpy(e, all, m * sizeof *e);
    qsort(e, m, sizeof *e, by_event_key);
    const tg_event *mine = run->ev;
    for (size_t k = 0, own = 0; k < m; k++) {
        tg_cluster_rec *cr = &run->cl[e[k].id];
        if (e[k].exits) {
            cr->exit_time = sim->t - run->t_open;
            run->discharged++;
            run->discharged_mass += cr->mass;
            run->t_last_exit = sim->t;
        }
        if (e[k].removed) {
            run->removed++;
            run->removed_mass += cr->mass;
        }
        /* this rank's own are in its list in the same order */
        if (own < (size_t)n && mine[own].key == e[k].key) {
            if (mine[own].removed)
                tg_sim_remove_body(sim, mine[own].b);
            own++;
        }
    }
    free(e);
    return TG_OK;
}

tg_status tg_run_advance_phase(tg_run *run, tg_error *err)
{
    tg_status st = TG_OK;
    tg_sim *sim = run->sim;
    const tg_case *c = &run->c;
    double t = sim->t;
    switch (run->phase) {
    case TG_PHASE_FILL:
        if (sim->max_overlap > run->max_overlap_fill)
            run->max_overlap_fill = sim->max_overlap;
        if (run->inserted < c->count && t >= run->next_batch - 0.5 * c->dt) {
            fill_batch(run);
            run->next_batch += c->fill_interval;
        }
        if (run->inserted >= c->count) {
            run->phase = TG_PHASE_SETTLE;
            run->t_fill_end = t;
        }
        break;
    case TG_PHASE_SETTLE:
        if (tg_run_max_speed(run) < c->rest_speed) {
            if (run->rest_since < 0.0)
                run->rest_since = t;
        } else {
            run->rest_since = -1.0;
        }
        if (run->rest_since >= 0.0 && t - run->rest_since >= c->hold_time) {
            run->settle_end = TG_SETTLE_REST;
            st = open_outlet(run, err);
        } else if (t - run->t_fill_end >= c->settle_max_time) {
            run->settle_end = TG_SETTLE_TIMEOUT;
            st = open_outlet(run, err);
        }
        break;
    case TG_PHASE_DISCHARGE: {
        int64_t k[2] = {0, 0}; /* clusters present (removed ones until the rebuild), resident */
        for (int b = 0; b < sim->b.n; b++)
            if (!sim->b.ghost[b]) {
                k[0]++;
                k[1] += sim->b.pos[b].z > 0.0;
            }
        tg_comm_sum_long(tg_ranks_comm(sim), k, 2);
        const int64_t present = k[0], resident = k[1];
        if (resident == 0 && present == 0) {
            run->end_reason = "bed empty";
            run->phase = TG_PHASE_DONE;
        } else if (resident > 0 && t - run->t_last_exit >= c->arch_time) {
            run->arched = 1;
            run->end_reason = "arch: nothing left the bed for discharge.arch_time";
            run->phase = TG_PHASE_DONE;
        } else if (c->discharge_max_time > 0.0 && t - run->t_open >= c->discharge_max_time - 0.5 * c->dt) {
            run->end_reason = "discharge.max_time after opening";
            run->phase = TG_PHASE_DONE;
        }
        break;
    }
    case TG_PHASE_DONE:
        break;
    }
    if (run->phase != TG_PHASE_DONE && t >= c->end_time - 0.5 * c->dt) {
        run->end_reason = "end time";
        run->phase = TG_PHASE_DONE;
    }
    return st;
}

/* The worst overlap of the list's pairs at the state: its size and the
 * ids of its clusters (a and b, -1 if none). */
static double worst_pair(const tg_sim *sim, long long *a, long long *b)
{
    const tg_spheres *S = &sim->s;
    double worst = -1.0;
    *a = *b = -1;
    /* both parts of the list (sim.h, tg_late) */
    for (int part = 0; part < 2; part++) {
        const tg_pairs *P = part ? &sim->q : &sim->p;
        const int ns = P->start && P->ns <= S->n ? P->ns : 0;
        for (int i = 0; i < ns; i++)
            for (int p = P->start[i]; p < P->start[i + 1]; p++) {
                int j = P->j[p];
                double dx = S->kin[j].x - S->kin[i].x, dy = S->kin[j].y - S->kin[i].y, dz = S->kin[j].z - S->kin[i].z;
                double ov = (S->rad[i] + S->rad[j] - sqrt(dx * dx + dy * dy + dz * dz)) /
                            fmin(S->rad[i], S->rad[j]);
                if (ov > worst) {
                    worst = ov;
                    *a = sim->b.id[S->body[i]];
                    *b = sim->b.id[S->body[j]];
                }
            }
    }
    return worst;
}

/* The run stops on a runaway overlap or speed anywhere in the bed; on
 * ranks every rank answers alike, from the whole bed's maxima (exact). */
static tg_status health(tg_run *run, tg_error *err)
{
    tg_sim *sim = run->sim;
    tg_comm *comm = tg_ranks_comm(sim);
    double ov = sim->max_overlap;
    tg_comm_max(comm, &ov, 1);
    if (ov > run->c.max_overlap) {
        /* rare: find the culprit by a second look at the contacts */
        long long a, b;
        double worst = worst_pair(sim, &a, &b), w = worst;
        tg_comm_max(comm, &w, 1);
        int64_t ids[2] = {worst == w ? a : -1, worst == w ? b : -1};
        tg_comm_max_long(comm, ids, 2);
        err->code = TG_EHEALTH;
        if (w >= ov * (1.0 - 1e-9))
            snprintf(err->msg, sizeof err->msg,
                     "runaway overlap at t = %.6f s: clusters %lld and %lld overlap by %.3g of the "
                     "radius, above health.max_overlap = %g (dt too large, or clusters dropped "
                     "too fast?)",
                     sim->t, (long long)ids[0], (long long)ids[1], ov, run->c.max_overlap);
        else
            snprintf(err->msg, sizeof err->msg,
                     "runaway overlap at t = %.6f s: a cluster overlaps a wall by %.3g of the "
                     "radius, above health.max_overlap = %g (dt too large?)",
                     sim->t, ov, run->c.max_overlap);
        return TG_EHEALTH;
    }
    /* the first too fast in the bed's order */
    const tg_bodies *B = &sim->b;
    int64_t cur[2], first[2] = {-INT64_MAX, -1}; /* -key, id */
    double v = 0.0;
    tg_ranks_key_cursor(sim, cur);
    for (int b = 0; b < B->n; b++) {
        if (B->ghost[b])
            continue;
        const int64_t key = tg_ranks_next_key(sim, b, cur);
        const double vb = v3_norm(B->vel[b]);
        if (vb > run->c.max_speed) {
            first[0] = -key;
            first[1] = B->id[b];
            v = vb;
            break;
        }
    }
    int64_t fk = first[0];
    tg_comm_max_long(comm, &fk, 1);
    if (fk == -INT64_MAX)
        return TG_OK;
    int64_t id = first[0] == fk ? first[1] : -1;
    double vv = first[0] == fk ? v : 0.0;
    tg_comm_max_long(comm, &id, 1);
    tg_comm_max(comm, &vv, 1);
    err->code = TG_EHEALTH;
    snprintf(err->msg, sizeof err->msg,
             "runaway speed at t = %.6f s: cluster %lld moves at %.3g m/s, above "
             "health.max_speed = %g",
             sim->t, (long long)id, vv, run->c.max_speed);
    return TG_EHEALTH;
}


void tg_run_print_profile(const tg_run *run, FILE *f)
{
    double sec[8];
    const char *names[8];
    int n = tg_sim_get_profile(run->sim, sec, names, 8);
    /* this process's part of the run: its timers started at zero here */
    double total = run->wall_time - run->prof_wall0, known = run->output_time;
    long steps = run->sim->step - run->prof_step0, ss = run->sphere_steps - run->prof_ss0;
    for (int k = 0; k < n; k++)
        known += sec[k];
    fprintf(f, "profile: %.3f s wall, %ld steps, %.4g sphere-steps/s", total, steps,
            total > 0 ? ss / total : 0.0);
    if (run->prof_step0 > 0)
        fprintf(f, " (since the resume at step %ld)", run->prof_step0);
    fprintf(f, "\n");
    for (int k = 0; k < n; k++)
        fprintf(f, "  %-26s %9.3f s %6.1f %%\n", names[k], sec[k], total > 0 ? 100 * sec[k] / total : 0.0);
    fprintf(f, "  %-26s %9.3f s %6.1f %%\n", "output (rows, snapshots)", run->output_time,
            total > 0 ? 100 * run->output_time / total : 0.0);
    fprintf(f, "  %-26s %9.3f s %6.1f %%\n", "entanglement", run->ent_time,
            total > 0 ? 100 * run->ent_time / total : 0.0);
    known += run->ent_time;
    fprintf(f, "  %-26s %9.3f s %6.1f %%\n", "protocol and the rest", total - known,
            total > 0 ? 100 * (total - known) / total : 0.0);
}

tg_status tg_run_step(tg_run *run, tg_error *err)
{
    run->sphere_steps += tg_ranks_sphere_count(run->sim);
    tg_status st = tg_sim_step(run->sim, 1, err);
    if (st == TG_OK)
        st = account(run, err);
    return st == TG_OK ? health(run, err) : st;
}

tg_status tg_run_entanglement(tg_run *run, tg_entangle_stats *out, tg_error *err)
{
    return tg_bed_entangle(run, out, err);
}
