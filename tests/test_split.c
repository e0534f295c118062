/* The list in two parts (sim.h, tg_late) computes what the whole list
 * computes, and a checkpoint of version 3 or before, which holds the list
 * whole, resumes.
 *
 * The tests' own case (spawn_util.h) is run to t = 0.45 s (filling: clusters
 * fall onto the bed, so pairs apart at a rebuild come into contact before
 * the next), its list rebuilt, stepped on to a step with late contacts and
 * checkpointed (version 4). Two copies are loaded, A and B.
 * In B this program joins the two parts into one list by hand, independently
 * of grid.c: every sphere's pairs of both parts merged by partner pid, each
 * with its spring (its own, its late contact's, or none) and contact flag.
 * Then:
 * (1) a rebuild's part in contact is exactly the pairs in contact at the
 *     pass before it (pid pairs compared), and both parts hold pairs;
 * (2) one step of each: the same number of contacts, and every cluster's
 *     contact force and torque within 1e-12 of the largest (the sums add the
 *     late contacts last in A, in list order in B: only the rounding
 *     differs); with late contacts in that step (the test has something to
 *     test);
 * (3) B is checkpointed and made a version-3 file (the part apart's fields
 *     dropped): it loads, with the list whole, and after 2,000 steps (which
 *     rebuild, and split, the list) its state hash is B's bit for bit.
 */
#include "check.h"
#include "run_util.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* B's list joined: the two parts merged into sim->p, sim->q emptied. */
static int join_list(tg_sim *sim)
{
    tg_pairs *P = &sim->p, *Q = &sim->q;
    const int ns = sim->s.n, n = P->n + Q->n;
    int32_t *start = malloc(((size_t)ns + 2) * sizeof *start), *pi = malloc(((size_t)n + 1) * 4),
            *pj = malloc(((size_t)n + 1) * 4), *rstart = calloc((size_t)ns + 2, 4),
            *rlist = malloc(((size_t)n + 1) * 4);
    uint32_t *jpid = malloc(((size_t)n + 1) * 4);
    double *xi = malloc(((size_t)n + 1) * 24);
    uint8_t *touch = malloc((size_t)n + 1);
    if (!start || !pi || !pj || !rstart || !rlist || !jpid || !xi || !touch)
        return -1;
    int k = 0;
    for (int s = 0; s < ns; s++) {
        start[s] = k;
        int p = P->start[s], q = Q->start[s];
        while (p < P->start[s + 1] || q < Q->start[s + 1]) {
            const int fromp = q >= Q->start[s + 1] ||
                              (p < P->start[s + 1] && P->jpid[p] < Q->jpid[q]);
            const double *x = fromp ? P->xi + 3 * (size_t)p : tg_late_xi(&sim->late, q);
            static const double none[3] = {0, 0, 0};
            pi[k] = s;
            pj[k] = fromp ? P->j[p] : Q->j[q];
            jpid[k] = fromp ? P->jpid[p] : Q->jpid[q];
            touch[k] = fromp ? P->touch[p] : x != NULL;
            memcpy(xi + 3 * (size_t)k, x ? x : none, 24);
            k++;
            if (fromp)
                p++;
            else
                q++;
        }
    }
    start[ns] = k;
    /* the reverse index: by partner, in pair order */
    for (int p = 0; p < n; p++)
        rstart[pj[p] + 1]++;
    for (int s = 0; s < ns; s++)
        rstart[s + 1] += rstart[s];
    int32_t *fill = malloc(((size_t)ns + 1) * 4);
    memcpy(fill, rstart, ((size_t)ns + 1) * 4);
    for (int p = 0; p < n; p++)
        rlist[fill[pj[p]]++] = p;
    free(fill);
    free(P->start); free(P->i); free(P->j); free(P->jpid); free(P->xi); free(P->touch);
    free(P->rstart); free(P->rlist);
    P->start = start; P->i = pi; P->j = pj; P->jpid = jpid; P->xi = xi; P->touch = touch;
    P->rstart = rstart; P->rlist = rlist;
    P->n = n;
    P->cap = P->wcap = P->xcap = n + 1;
    P->cap_s = P->wcap_s = ns + 2;
    Q->n = 0;
    memset(Q->start, 0, ((size_t)ns + 1) * sizeof *Q->start);
    memset(Q->rstart, 0, ((size_t)ns + 1) * sizeof *Q->rstart);
    return tg_late_clear(&sim->late, sim->q.n) || tg_contact_prepare(sim) ? -1 : 0;
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* The pairs (owner pid << 32 | partner pid), sorted: in contact at the last
 * pass (whole = 0: those of the part in contact with its flag set, and the
 * late contacts), or (whole = 1) every pair of the part in contact. */
static uint64_t *contact_keys(const tg_sim *sim, size_t *n, int whole)
{
    const tg_pairs *P = &sim->p, *Q = &sim->q;
    uint64_t *k = malloc(((size_t)P->n + Q->n + 1) * sizeof *k);
    size_t m = 0;
    for (int s = 0; k && s < sim->s.n; s++) {
        const uint64_t o = (uint64_t)sim->s.pid[s] << 32;
        for (int p = P->start[s]; p < P->start[s + 1]; p++)
            if (whole || P->touch[p])
                k[m++] = o | P->jpid[p];
        for (int q = Q->start[s]; !whole && q < Q->start[s + 1]; q++)
            if (sim->late.n > 0 && tg_late_xi(&sim->late, q))
                k[m++] = o | Q->jpid[q];
    }
    if (k)
        qsort(k, m, sizeof *k, cmp_u64);
    *n = m;
    return k;
}

typedef struct {
    char name[72];
    const unsigned char *data;
    uint64_t len;
} fld;

/* The version-3 twin of version-4 file `in`: the part apart dropped. */
static int to_version3(const char *in, const char *out)
{
    size_t n;
    unsigned char *img = (unsigned char *)tg_read_file(in, &n);
    if (!img || n < 32)
        return -1;
    uint64_t payload;
    memcpy(&payload, img + 16, 8);
    unsigned char *o = malloc(n);
    size_t at = 24;
    for (uint64_t off = 24; off < 24 + payload;) {
        uint32_t nl;
        uint64_t len;
        memcpy(&nl, img + off, 4);
        memcpy(&len, img + off + 4, 8);
        const size_t whole = 12 + nl + len;
        const char *name = (const char *)img + off + 12;
        const int drop = (nl >= 5 && !memcmp(name, "apart", 5)) || (nl >= 5 && !memcmp(name, "late.", 5));
        if (!drop) {
            memcpy(o + at, img + off, whole);
            at += whole;
        }
        off += whole;
    }
    uint32_t ver = 3;
    uint64_t pl = at - 24;
    memcpy(o, img, 16);
    memcpy(o + 8, &ver, 4);
    memcpy(o + 16, &pl, 8);
    uint64_t h = tg_fnv1a(o, at);
    memcpy(o + at, &h, 8);
    int bad = tg_write_file(out, (const char *)o, at + 8) != 0;
    free(o);
    free(img);
    return bad ? -1 : 0;
}

int main(void)
{
    char dir[1024], p4[1200], pb[1200], p3[1200];
    tg_run *run = tg_test_run_to("tangle_split", 0.45, dir, sizeof dir);
    if (!run)
        return 1;
    snprintf(p4, sizeof p4, "%s/a.ckpt", dir);
    snprintf(pb, sizeof pb, "%s/b.ckpt", dir);
    snprintf(p3, sizeof p3, "%s/b3.ckpt", dir);
    tg_error err = {0};
    /* (1) the pairs in contact at the last pass, then a rebuild */
    tg_sim *s0 = run->sim;
    size_t n0;
    uint64_t *k0 = contact_keys(s0, &n0, 0);
    tg_sim_request_rebuild(s0);
    CHECK("(1) one step with a rebuild", tg_sim_step(s0, 1, &err) == TG_OK);
    size_t n1;
    uint64_t *k1 = contact_keys(s0, &n1, 1);
    int same = n0 == n1 && k0 && k1 && !memcmp(k0, k1, n0 * sizeof *k0);
    printf("     %zu pairs in contact before the rebuild; after it %d pairs in the part in "
           "contact, %d apart\n", n0, s0->p.n, s0->q.n);
    CHECK("(1) the part in contact is the pairs in contact at the last pass", same);
    CHECK("(1) both parts hold pairs", s0->p.n > 0 && s0->q.n > 0);
    free(k0);
    free(k1);
    /* on to a step with late contacts, which the next likely has too */
    int steps = 0;
    while (steps < 4000 && s0->late.n == 0 && tg_sim_step(s0, 1, &err) == TG_OK)
        steps++;
    printf("     %d steps on: %d late contacts\n", steps, s0->late.n);
    if (tg_checkpoint_write(run, p4, &err) != TG_OK) {
        printf("FAIL writing the checkpoint: %s\n", err.msg);
        return 1;
    }
    tg_run_free(run);

    tg_run *a = NULL, *b = NULL;
    if (tg_run_load(p4, NULL, &a, &err) != TG_OK || tg_run_load(p4, NULL, &b, &err) != TG_OK) {
        printf("FAIL loading: %s\n", err.msg);
        return 1;
    }
    CHECK("(2) the list joined by hand", join_list(b->sim) == 0);
    CHECK("(2) B's list is whole", b->sim->q.n == 0 && b->sim->p.n == a->sim->p.n + a->sim->q.n);
    tg_error e1 = {0}, e2 = {0};
    CHECK("(2) one step of each",
          tg_sim_step(a->sim, 1, &e1) == TG_OK && tg_sim_step(b->sim, 1, &e2) == TG_OK);
    const tg_bodies *A = &a->sim->b, *B = &b->sim->b;
    double fmax = 0.0, tmax = 0.0, df = 0.0, dt = 0.0;
    for (int k = 0; k < A->n && A->n == B->n; k++) {
        const double fa[3] = {A->force[k].x, A->force[k].y, A->force[k].z},
                     fb[3] = {B->force[k].x, B->force[k].y, B->force[k].z},
                     ta[3] = {A->torque[k].x, A->torque[k].y, A->torque[k].z},
                     tb[3] = {B->torque[k].x, B->torque[k].y, B->torque[k].z};
        for (int d = 0; d < 3; d++) {
            fmax = fabs(fa[d]) > fmax ? fabs(fa[d]) : fmax;
            tmax = fabs(ta[d]) > tmax ? fabs(ta[d]) : tmax;
            df = fabs(fa[d] - fb[d]) > df ? fabs(fa[d] - fb[d]) : df;
            dt = fabs(ta[d] - tb[d]) > dt ? fabs(ta[d] - tb[d]) : dt;
        }
    }
    printf("     one step: %d contacts (A) %d (B), of which %d late in A; largest force %.4g N, "
           "torque %.4g N m; differences %.3g, %.3g\n",
           a->sim->contacts, b->sim->contacts, a->sim->late.n, fmax, tmax, df, dt);
    CHECK("(2) late contacts in that step (the test has something to test)", a->sim->late.n > 0);
    CHECK("(2) the same contacts", a->sim->contacts == b->sim->contacts);
    CHECK("(2) the same bodies", A->n == B->n && A->n > 0);
    CHECK_ABS("(2) contact forces: largest difference / largest force", df / fmax, 0.0, 1e-12);
    CHECK_ABS("(2) contact torques: largest difference / largest torque", dt / tmax, 0.0, 1e-12);

    /* (3) B as a version-3 file */
    CHECK("(3) B checkpointed", tg_checkpoint_write(b, pb, &err) == TG_OK);
    CHECK("(3) made a version-3 file", to_version3(pb, p3) == 0);
    CHECK_ABS("(3) its version", tg_checkpoint_version(p3), 3, 0);
    tg_run *d = NULL;
    tg_status sd = tg_run_load(p3, NULL, &d, &err);
    CHECK("(3) the version-3 file loads", sd == TG_OK);
    if (sd != TG_OK) {
        printf("     %s\n", err.msg);
        return check_done();
    }
    CHECK("(3) with the list whole", d->sim->q.n == 0 && d->sim->p.n == b->sim->p.n);
    const long r0 = b->sim->rebuilds;
    CHECK("(3) both step", tg_sim_step(b->sim, 2000, &e1) == TG_OK && tg_sim_step(d->sim, 2000, &e2) == TG_OK);
    uint64_t hb = tg_sim_state_hash(b->sim), hd = tg_sim_state_hash(d->sim);
    printf("     after 2000 steps: hash %016llx (B) %016llx (version 3), %ld rebuilds\n",
           (unsigned long long)hb, (unsigned long long)hd, b->sim->rebuilds - r0);
    CHECK("(3) they rebuilt (and split) the list", b->sim->rebuilds > r0 && b->sim->q.n > 0);
    CHECK("(3) the version-3 file resumes bit for bit like B", hb == hd);
    tg_run_free(a);
    tg_run_free(b);
    tg_run_free(d);
    return check_done();
}
