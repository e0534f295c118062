/* output.c: what a run reports (SPEC §1.8).
 *
 *  timeseries.csv  one row per output interval, SI units in the header;
 *  summary.txt     "key value" lines: the settled bed, the discharge, speed;
 *  clusters.csv    per cluster: id, shape, settled position and layer, exit
 *                  (residence) time since opening, empty if it never left.
 * Files other than the time series are written whole to a temporary name
 * and renamed, so a crash never leaves half a file.
 */
#include "output.h"
#include "bed/bed.h"
#include "core/error.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char *ts_header =
    "time_s,phase,resident,inserted,falling,removed,discharged,discharged_mass_kg,"
    "rate_clusters_per_s,rate_kg_per_s,kinetic_energy_J,contacts,wall_contacts,"
    "max_overlap_per_radius,inserted_mass_kg,resident_mass_kg,falling_mass_kg,removed_mass_kg,"
    "entangled_mean,entangled_fraction,max_speed_m_per_s\n";

tg_status tg_write_atomic(const char *path, const char *text, size_t len, tg_error *err)
{
    char tmp[2048];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        err->code = TG_EIO;
        snprintf(err->msg, sizeof err->msg, "cannot write %s: %s", tmp, strerror(errno));
        return TG_EIO;
    }
    size_t w = fwrite(text, 1, len, f);
    int bad = w != len || fflush(f) != 0 || fsync(fileno(f)) != 0;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        err->code = TG_EIO;
        snprintf(err->msg, sizeof err->msg, "cannot write %s: %s", path, strerror(errno));
        return TG_EIO;
    }
    return TG_OK;
}

int tg_mkdir_p(const char *dir)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0777) && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(buf, 0777) && errno != EEXIST ? -1 : 0;
}

tg_status tg_output_open(tg_run *run, tg_error *err)
{
    if (tg_mkdir_p(run->outdir)) {
        err->code = TG_EIO;
        snprintf(err->msg, sizeof err->msg, "cannot create %s: %s", run->outdir, strerror(errno));
        return TG_EIO;
    }
    char path[2048];
    snprintf(path, sizeof path, "%s/timeseries.csv", run->outdir);
    if (run->resumed) {
        /* cut back to the checkpoint: no row doubled, none lost */
        if (truncate(path, run->ts_offset) == 0)
            run->ts = fopen(path, "a");
    } else {
        /* the effective case, for anyone who reads the folder later
         * (tangle entangle, studies) */
        char cpath[2048], *text = tg_case_to_text(&run->c);
        snprintf(cpath, sizeof cpath, "%s/case.ini", run->outdir);
        tg_status st = text ? tg_write_atomic(cpath, text, strlen(text), err)
                            : tg_error_set(err, TG_ENOMEM, "out of memory");
        free(text);
        if (st != TG_OK)
            return st;
        run->ts = fopen(path, "w");
        if (run->ts)
            fputs(ts_header, run->ts);
    }
    if (!run->ts) {
        err->code = TG_EIO;
        snprintf(err->msg, sizeof err->msg, "cannot write %s: %s", path, strerror(errno));
        return TG_EIO;
    }
    return TG_OK;
}

void tg_output_close(tg_run *run)
{
    if (run->ts)
        fclose(run->ts);
    run->ts = NULL;
}

/* The latest time the run can end, as far as its phase tells: the
 * discharge's max_time bounds it once the outlet opens, and the settle's
 * as well once the fill is over; a run that is done ends now. */
static double latest_end(const tg_run *run)
{
    const tg_case *c = &run->c;
    double end = c->end_time, after = -1.0;
    if (run->phase == TG_PHASE_DONE)
        return run->sim->t;
    if (c->discharge_max_time > 0 && run->phase == TG_PHASE_DISCHARGE)
        after = run->t_open + c->discharge_max_time;
    else if (c->discharge_max_time > 0 && run->phase == TG_PHASE_SETTLE)
        after = run->t_fill_end + c->settle_max_time + c->discharge_max_time;
    return after >= 0 && after < end ? after : end;
}

static void progress(tg_run *run, const tg_run_counts *k, int final)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double now = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
    if (!run->log || (!final && now < run->next_progress))
        return;
    run->next_progress = now + (run->log_every > 0 ? run->log_every : run->c.progress_interval);
    double wall = run->wall_time + (run->wall_start > 0 ? now - run->wall_start : 0.0);
    double rate = wall > 0 ? (double)run->sphere_steps / wall : 0.0;
    double t = run->sim->t, left = latest_end(run) - t;
    double eta = t > 0 && wall > 0 ? left * wall / t : 0.0;
    tg_run_log(run, final ? TG_LOG_LAST : TG_LOG_PROGRESS,
               "%-9s t = %7.3f s  clusters in bed %6d  %.3g sphere-steps/s  ~%.0f s left",
               tg_phase_name(run->phase), t, k->resident, rate, eta);
}

tg_status tg_output_row(tg_run *run, tg_error *err)
{
    tg_entangle_stats es;
    tg_status st = tg_bed_entangle(run, &es, err);
    if (st != TG_OK)
        return st;
    tg_run_counts k;
    tg_run_get_counts(run, &k);
    tg_sim_stats ss;
    tg_sim_get_stats(run->sim, &ss);
    double t = run->sim->t;
    double dtw = t - run->last_output_time;
    double rate = 0.0, rate_kg = 0.0;
    if (dtw > 0.0) {
        rate = (run->discharged - run->last_discharged) / dtw;
        rate_kg = (run->discharged_mass - run->last_discharged_mass) / dtw;
    }
    run->last_discharged = run->discharged;
    run->last_discharged_mass = run->discharged_mass;
    run->last_output_time = t;
    const double vmax = tg_run_max_speed(run); /* on ranks, every rank takes part */
    if (run->ts) {
        fprintf(run->ts, "%.6f,%s,%d,%d,%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%d,%d,%.6g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", t,
                tg_phase_name(run->phase), k.resident, k.inserted, k.falling, k.removed,
                k.discharged, k.discharged_mass, rate, rate_kg, ss.kinetic_energy, ss.contacts,
                ss.wall_contacts, ss.max_overlap, k.inserted_mass, k.resident_mass,
                k.falling_mass, k.removed_mass, es.mean, es.fraction, vmax);
        fflush(run->ts);
        progress(run, &k, run->phase == TG_PHASE_DONE);
    }
    return TG_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Text buffer that grows. */
typedef struct { char *s; size_t n, cap; int bad; } sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#include <stdarg.h>
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int w = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (w < 0) { b->bad = 1; return; }
        if (b->s && b->n + (size_t)w < b->cap) { b->n += (size_t)w; return; }
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + (size_t)w + 1) cap *= 2;
        char *ns = realloc(b->s, cap);
        if (!ns) { b->bad = 1; return; }
        b->s = ns;
        b->cap = cap;
    }
}

tg_status tg_output_final(tg_run *run, tg_error *err)
{
    int N = run->settled_count;
    double *ex = malloc((size_t)(N > 0 ? N : 1) * sizeof *ex);
    if (!ex) {
        err->code = TG_ENOMEM;
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return TG_ENOMEM;
    }
    int ne = 0;
    for (int i = 0; i < run->inserted; i++)
        if (run->cl[i].exit_time >= 0.0)
            ex[ne++] = run->cl[i].exit_time;
    qsort(ex, (size_t)ne, sizeof *ex, cmp_double);
    /* time for a fraction f of the settled bed to leave: the exit time of the
     * ceil(f N)-th cluster */
    double tf[3] = {NAN, NAN, NAN}, fr[3] = {0.2, 0.5, 0.9};
    double t80 = NAN;
    for (int k = 0; k < 3; k++) {
        int idx = (int)ceil(fr[k] * N) - 1;
        if (N > 0 && idx < ne && idx >= 0) tf[k] = ex[idx];
    }
    int i80 = (int)ceil(0.8 * N) - 1;
    if (N > 0 && i80 < ne && i80 >= 0) t80 = ex[i80];
    /* steady part: from 20% to 80% discharged */
    double rate = NAN, rate_kg = NAN;
    if (isfinite(tf[0]) && isfinite(t80) && t80 > tf[0]) {
        rate = (i80 - (int)ceil(0.2 * N) + 1) / (t80 - tf[0]);
        rate_kg = rate * (run->discharged > 0 ? run->discharged_mass / run->discharged : 0.0);
    }
    free(ex);

    sbuf b = {0};
    double wall = run->wall_time;
    sb_printf(&b, "case %s\nname %s\n", run->c.path, run->c.name);
    sb_printf(&b, "end_reason %s\n", run->end_reason);
    sb_printf(&b, "shapes");
    for (int k = 0; k < run->c.nshapes; k++)
        sb_printf(&b, "%s %s %.6g", k ? "," : "", run->c.shape[k], run->c.fraction[k]);
    sb_printf(&b, "\n");
    sb_printf(&b, "bed_diameter_m %.6g\n", run->c.bed_diameter);
    sb_printf(&b, "outlet_diameter_m %.6g\n", run->c.outlet_diameter);
    sb_printf(&b, "element_radius_m %.6g\n", run->c.radius);
    sb_printf(&b, "clusters_inserted %d\n", run->inserted);
    sb_printf(&b, "fill_mode %s\n", run->c.fill_follow ? "follow" : "top");
    sb_printf(&b, "max_overlap_fill_per_radius %.6g\n", run->max_overlap_fill);
    sb_printf(&b, "time_fill_end_s %.6f\n", run->t_fill_end);
    sb_printf(&b, "time_open_s %.6f\n", run->t_open);
    sb_printf(&b, "settle_end %s\n", run->settle_end[0] ? run->settle_end : "-");
    sb_printf(&b, "settled_clusters %d\n", run->settled_count);
    sb_printf(&b, "settled_bed_height_m %.6g\n", run->bed_height);
    if (isfinite(run->packing_fraction))
        sb_printf(&b, "settled_packing_fraction %.6g\n", run->packing_fraction);
    else
        sb_printf(&b, "settled_packing_fraction - (%s)\n", run->settled_count ? "the bed is too shallow for the probe region (docs/model.md 8.4)" : "the outlet never opened");
    {
        /* the settled bed's entanglement (docs/model.md): over the clusters
         * present when the outlet opened */
        long sum = 0;
        int nset = 0, hooked = 0;
        for (int i = 0; i < run->inserted; i++)
            if (run->cl[i].layer >= 0 && run->ent_settled[i] >= 0) {
                nset++;
                sum += run->ent_settled[i];
                hooked += run->ent_settled[i] > 0;
            }
        if (nset)
            sb_printf(&b, "settled_entangled_mean %.6g\nsettled_entangled_fraction %.6g\n",
                      (double)sum / nset, (double)hooked / nset);
        else
            sb_printf(&b, "settled_entangled_mean -\nsettled_entangled_fraction -\n");
    }
    sb_printf(&b, "discharged_clusters %d\n", run->discharged);
    sb_printf(&b, "discharged_mass_kg %.9g\n", run->discharged_mass);
    /* a quantity that does not exist is "-", with a line that says why */
    const char *why_frac = !run->settled_count ? "the outlet never opened"
                           : run->arched      ? "the bed arched first"
                                              : "the run ended first";
    if (isfinite(rate)) {
        sb_printf(&b, "mean_discharge_rate_clusters_per_s %.6g\n", rate);
        sb_printf(&b, "mean_discharge_rate_kg_per_s %.6g\n", rate_kg);
    } else {
        sb_printf(&b, "mean_discharge_rate_clusters_per_s -\nmean_discharge_rate_kg_per_s -\n");
        sb_printf(&b, "mean_discharge_rate_why 80%% of the settled bed never left: %s (%s)\n", why_frac,
                  run->end_reason);
    }
    const char *tfn[3] = {NULL, "time_to_50pc_s", "time_to_90pc_s"};
    for (int k = 1; k < 3; k++) {
        if (isfinite(tf[k]))
            sb_printf(&b, "%s %.6g\n", tfn[k], tf[k]);
        else
            sb_printf(&b, "%s - (%.0f%% never left: %s)\n", tfn[k], 100 * fr[k], why_frac);
    }
    /* what had left at fixed times after opening: defined where the run
     * lasted that long, or ended for good before (empty, arched) */
    double t_after = run->t_open >= 0.0 ? run->sim->t - run->t_open : -1.0;
    int final = run->arched || !strcmp(run->end_reason, "bed empty");
    static const double at_s[3] = {5.0, 10.0, 20.0};
    for (int k = 0; k < 4; k++) {
        char tag[16];
        double T = k < 3 ? at_s[k] : t_after;
        if (k < 3) snprintf(tag, sizeof tag, "%.0fs", T);
        else snprintf(tag, sizeof tag, "end");
        if (run->t_open < 0.0 || (k < 3 && t_after < T - 0.5 * run->c.dt && !final)) {
            sb_printf(&b, "discharged_clusters_%s -\ndischarged_fraction_%s -\ndischarged_mass_%s_kg - (%s)\n",
                      tag, tag, tag, run->t_open < 0.0 ? "the outlet never opened" : "the run ended before");
            continue;
        }
        int nd = 0;
        double md = 0.0;
        for (int i = 0; i < run->inserted; i++)
            if (run->cl[i].exit_time >= 0.0 && (k == 3 || run->cl[i].exit_time <= T)) {
                nd++;
                md += run->cl[i].mass;
            }
        sb_printf(&b, "discharged_clusters_%s %d\ndischarged_fraction_%s %.6g\ndischarged_mass_%s_kg %.9g\n", tag, nd,
                  tag, N > 0 ? (double)nd / N : 0.0, tag, md);
        if (k == 1)
            sb_printf(&b, "rate_first_10s_clusters_per_s %.6g\nrate_first_10s_kg_per_s %.6g\n", nd / 10.0, md / 10.0);
    }
    sb_printf(&b, "time_after_opening_s %.6f\n", t_after > 0.0 ? t_after : 0.0);
    sb_printf(&b, "arched %s\n", run->arched ? "yes" : "no");
    if (run->arched)
        sb_printf(&b, "time_arched_s %.6f\n", run->t_last_exit - run->t_open);
    else
        sb_printf(&b, "time_arched_s - (no arch)\n");
    sb_printf(&b, "simulated_time_s %.6f\n", run->sim->t);
    sb_printf(&b, "steps %ld\n", run->sim->step);
    sb_printf(&b, "wall_time_s %.3f\n", wall);
    sb_printf(&b, "sphere_steps %ld\n", run->sphere_steps);
    sb_printf(&b, "sphere_steps_per_s %.4g\n", wall > 0 ? run->sphere_steps / wall : 0.0);
    tg_status st = TG_OK;
    char path[2048];
    if (b.bad) st = TG_ENOMEM;
    snprintf(path, sizeof path, "%s/summary.txt", run->outdir);
    if (st == TG_OK) st = tg_write_atomic(path, b.s, b.n, err);

    b.n = 0;
    sb_printf(&b, "id,shape,x_settled_m,y_settled_m,z_settled_m,layer,exit_time_s,entangled_settled\n");
    for (int i = 0; i < run->inserted; i++) {
        const tg_cluster_rec *c = &run->cl[i];
        sb_printf(&b, "%d,\"%s\",", i, run->c.shape[c->shape]);
        if (c->layer >= 0)
            sb_printf(&b, "%.6f,%.6f,%.6f,%d,", c->settled[0], c->settled[1], c->settled[2], c->layer);
        else
            sb_printf(&b, ",,,,");
        if (c->exit_time >= 0.0) sb_printf(&b, "%.6f,", c->exit_time);
        else sb_printf(&b, ",");
        if (run->ent_settled[i] >= 0) sb_printf(&b, "%d\n", run->ent_settled[i]);
        else sb_printf(&b, "\n");
    }
    snprintf(path, sizeof path, "%s/clusters.csv", run->outdir);
    if (b.bad && st == TG_OK) st = TG_ENOMEM;
    if (st == TG_OK) st = tg_write_atomic(path, b.s, b.n, err);
    free(b.s);
    return st;
}
