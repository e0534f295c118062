/* The Verlet half list (grid.c) holds exactly the pairs a brute-force search
 * finds, and nothing else.
 *
 * 10,000 element spheres: 9,400 single spheres with radii spread uniformly
 * over [0.005, 0.015] m (41 sphere shapes) and 200 rod(3) clusters (radii
 * 0.006 and 0.012 m, random orientations and spins), placed uniformly at
 * random without overlap in a 0.8 m box (solid fraction about 0.1), with
 * random velocities, no gravity, no walls. After every rebuild (the first
 * one, natural ones triggered by the skin criterion, forced ones from
 * tg_sim_request_rebuild, and one where three clusters jump 2 m out of the
 * cloud so that the grid has to coarsen its cells) the list must equal, as a
 * set of pid pairs, the pairs of spheres of different bodies with centre
 * distance < r_i + r_j + skin at the rebuild positions (lists built on one
 * thread, the forced ones on two); each pair exactly once, stored under the
 * lower pid, every owner's partners strictly ascending in pid, j and jpid
 * consistent, no pair inside one cluster.
 *
 * At every step (between rebuilds too) every pair actually in contact
 * (distance < r_i + r_j) must be in the list, and the library's contact count
 * must equal the reference count: the skin criterion works.
 *
 * The reference is an O(N^2) search at five of the checks; the others use a
 * simple grid search of the test's own, which is first shown to agree with the
 * O(N^2) search exactly. Distances are computed in the library's floating
 * point order (owner = lower pid, (r_i + skin) + r_j), so the sets must agree
 * exactly, with no boundary tolerance.
 */
#include "check.h"
#include "rng.h"
#include "step/sim.h"
#include "tangle.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- deterministic random numbers (rng.h) -------------------------------- */
static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static double urand(double lo, double hi) { return lo + (hi - lo) * rng_uniform(&rng_state); }

/* ---- the reference, indexed by pid ------------------------------------- */
#define N_SINGLE 9400
#define N_ROD 200
#define ROD_LEN 3
#define N_SPH (N_SINGLE + N_ROD * ROD_LEN)
#define N_RADII 41
#define BOX 0.8

static int ref_body[N_SPH];    /* body of each pid, from the order bodies were added */
static double ref_rad[N_SPH];  /* radius of each pid, from the shape it was made of */
static double px[N_SPH], py[N_SPH], pz[N_SPH];
static double rmax_all;

typedef struct {
    uint64_t *k;
    size_t n, cap;
} keyset;

static void ks_push(keyset *s, uint64_t key)
{
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 65536;
        s->k = realloc(s->k, s->cap * sizeof *s->k);
        if (!s->k) {
            fprintf(stderr, "out of memory\n");
            exit(99);
        }
    }
    s->k[s->n++] = key;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* Candidate criterion exactly as grid.c evaluates it, a < b in pid:
 * skin > 0 gives the list criterion, skin < 0 the contact criterion. */
static int within(int a, int b, double skin)
{
    double dx = px[b] - px[a], dy = py[b] - py[a], dz = pz[b] - pz[a];
    double rc = skin >= 0 ? (ref_rad[a] + skin) + ref_rad[b] : ref_rad[a] + ref_rad[b];
    return dx * dx + dy * dy + dz * dz < rc * rc;
}

/* O(N^2): all pairs of different bodies within the cut. *same_body gets the
 * number of pairs inside one cluster that the cut alone would admit. */
static void brute(double skin, keyset *out, long *same_body)
{
    out->n = 0;
    long sb = 0;
    for (int a = 0; a < N_SPH; a++)
        for (int b = a + 1; b < N_SPH; b++)
            if (within(a, b, skin)) {
                if (ref_body[a] == ref_body[b])
                    sb++;
                else
                    ks_push(out, (uint64_t)a << 32 | (uint64_t)b);
            }
    qsort(out->k, out->n, sizeof *out->k, cmp_u64);
    if (same_body)
        *same_body = sb;
}

/* The test's own grid search: cells of at least the largest cut, at most
 * 2 N of them. Same result as brute() (checked). */
static void gridsearch(double skin, keyset *out)
{
    static int head[2 * N_SPH + 2], next[N_SPH], cellof[N_SPH];
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int a = 0; a < N_SPH; a++) {
        double p[3] = {px[a], py[a], pz[a]};
        for (int d = 0; d < 3; d++) {
            if (p[d] < lo[d]) lo[d] = p[d];
            if (p[d] > hi[d]) hi[d] = p[d];
        }
    }
    double h = (2.0 * rmax_all + (skin > 0 ? skin : 0.0)) * 1.001;
    long dim[3], nc;
    for (;;) {
        nc = 1;
        for (int d = 0; d < 3; d++) {
            dim[d] = (long)((hi[d] - lo[d]) / h) + 1;
            nc *= dim[d];
        }
        if (nc <= 2L * N_SPH)
            break;
        h *= 1.5;
    }
    for (long c = 0; c < nc; c++)
        head[c] = -1;
    for (int a = 0; a < N_SPH; a++) {
        long c[3];
        double p[3] = {px[a], py[a], pz[a]};
        for (int d = 0; d < 3; d++) {
            c[d] = (long)((p[d] - lo[d]) / h);
            if (c[d] >= dim[d]) c[d] = dim[d] - 1;
        }
        cellof[a] = (int)((c[2] * dim[1] + c[1]) * dim[0] + c[0]);
        next[a] = head[cellof[a]];
        head[cellof[a]] = a;
    }
    out->n = 0;
    for (int a = 0; a < N_SPH; a++) {
        long c = cellof[a];
        long cx = c % dim[0], cy = (c / dim[0]) % dim[1], cz = c / (dim[0] * dim[1]);
        for (long z = cz - 1; z <= cz + 1; z++)
            for (long y = cy - 1; y <= cy + 1; y++)
                for (long x = cx - 1; x <= cx + 1; x++) {
                    if (x < 0 || y < 0 || z < 0 || x >= dim[0] || y >= dim[1] || z >= dim[2])
                        continue;
                    for (int b = head[(z * dim[1] + y) * dim[0] + x]; b >= 0; b = next[b])
                        if (b > a && ref_body[a] != ref_body[b] && within(a, b, skin))
                            ks_push(out, (uint64_t)a << 32 | (uint64_t)b);
                }
    }
    qsort(out->k, out->n, sizeof *out->k, cmp_u64);
}

/* Counts keys of a missing from b and of b missing from a (both sorted). */
static void set_diff(const keyset *a, const keyset *b, long *only_a, long *only_b)
{
    size_t i = 0, j = 0;
    long oa = 0, ob = 0;
    while (i < a->n || j < b->n) {
        if (j == b->n || (i < a->n && a->k[i] < b->k[j])) {
            oa++;
            i++;
        } else if (i == a->n || b->k[j] < a->k[i]) {
            ob++;
            j++;
        } else {
            i++;
            j++;
        }
    }
    *only_a = oa;
    *only_b = ob;
}

/* Copies the library's sphere positions (cur: x, else x0 = at the last
 * rebuild) into the pid-indexed arrays, checking pid, radius and body. */
static int load_positions(const tg_sim *sim, int cur)
{
    const tg_spheres *S = &sim->s;
    static unsigned char seen[N_SPH];
    memset(seen, 0, sizeof seen);
    int bad = 0;
    if (S->n != N_SPH)
        return 1;
    for (int i = 0; i < S->n; i++) {
        uint32_t q = S->pid[i];
        if (q >= N_SPH || seen[q]) {
            bad++;
            continue;
        }
        seen[q] = 1;
        /* bodies are reordered at rebuilds too: compare the body's id */
        if (S->rad[i] != ref_rad[q] || sim->b.id[S->body[i]] != ref_body[q])
            bad++;
        px[q] = cur ? S->kin[i].x : S->x0[i];
        py[q] = cur ? S->kin[i].y : S->y0[i];
        pz[q] = cur ? S->kin[i].z : S->z0[i];
    }
    return bad;
}

/* The library's list as a sorted key set, with its structural checks:
 * both of its parts (sim.h, tg_late: the pairs in contact at the rebuild
 * and those apart then), each in the canonical form, a pair in one of them
 * only. Returns the number of structural violations. */
static long list_keys(const tg_sim *sim, keyset *out, long *n_same_body)
{
    const tg_spheres *S = &sim->s;
    long bad = 0, sb = 0;
    out->n = 0;
    for (int part = 0; part < 2; part++) {
        const tg_pairs *P = part ? &sim->q : &sim->p;
        if (!P->start || P->ns != S->n || P->start[0] != 0 || P->start[S->n] != P->n) {
            bad++;
            continue;
        }
        for (int i = 0; i < S->n; i++) {
            if (P->start[i + 1] < P->start[i]) {
                bad++;
                continue;
            }
            uint32_t pi = S->pid[i];
            for (int p = P->start[i]; p < P->start[i + 1]; p++) {
                int j = P->j[p];
                if (j < 0 || j >= S->n || P->i[p] != i) {
                    bad++;
                    continue;
                }
                uint32_t pj = S->pid[j];
                if (P->jpid[p] != pj) bad++;                              /* j and jpid agree */
                if (pj <= pi) bad++;                                      /* owner has the lower pid */
                if (p > P->start[i] && P->jpid[p] <= P->jpid[p - 1]) bad++; /* strictly ascending */
                if (pi < N_SPH && pj < N_SPH && ref_body[pi] == ref_body[pj]) sb++;
                ks_push(out, (uint64_t)pi << 32 | (uint64_t)pj);
            }
        }
    }
    qsort(out->k, out->n, sizeof *out->k, cmp_u64);
    for (size_t k = 1; k < out->n; k++)
        if (out->k[k] == out->k[k - 1])
            bad++; /* a pair twice (in one part, or in both) */
    *n_same_body = sb;
    return bad;
}

static keyset ref, lib, ref2;
static int brute_left = 3; /* O(N^2) references still to do in phase 1 */
static int n_list_checks = 0;
static long list_fail = 0, max_pairs = 0, min_pairs = 1L << 40;

/* Compares the current list against the reference at the rebuild
 * positions. */
static void check_list(const tg_sim *sim, const char *when, int force_brute)
{
    char what[160];
    int bad_load = load_positions(sim, 0);
    long sb_list, only_ref, only_lib;
    long bad = list_keys(sim, &lib, &sb_list);
    int use_brute = force_brute || brute_left > 0;
    if (use_brute) {
        long sb_cut;
        brute(sim->par.skin, &ref, &sb_cut);
        brute_left--;
        /* the grid reference must agree with the O(N^2) one */
        gridsearch(sim->par.skin, &ref2);
        set_diff(&ref, &ref2, &only_ref, &only_lib);
        snprintf(what, sizeof what, "%s: test's grid search == O(N^2) search (%zu pairs)", when,
                 ref.n);
        CHECK(what, only_ref == 0 && only_lib == 0);
        snprintf(what, sizeof what,
                 "%s: cluster-internal pairs within the cut exist (%ld), so exclusion is tested",
                 when, sb_cut);
        CHECK(what, sb_cut >= (long)N_ROD * (ROD_LEN - 1));
    } else {
        gridsearch(sim->par.skin, &ref);
    }
    set_diff(&ref, &lib, &only_ref, &only_lib);
    int ok = bad_load == 0 && bad == 0 && sb_list == 0 && only_ref == 0 && only_lib == 0;
    n_list_checks++;
    if ((long)lib.n > max_pairs) max_pairs = (long)lib.n;
    if ((long)lib.n < min_pairs) min_pairs = (long)lib.n;
    if (!ok || use_brute) {
        snprintf(what, sizeof what,
                 "%s (%s): list == reference: %zu vs %zu pairs, %ld missing, %ld extra, "
                 "%ld structural, %ld same-body, %d bad spheres",
                 when, use_brute ? "O(N^2)" : "grid", lib.n, ref.n, only_ref, only_lib, bad,
                 sb_list, bad_load);
        CHECK(what, ok);
    }
    if (!ok)
        list_fail++;
}

static long contact_fail = 0, contact_steps = 0, max_contacts = 0, total_contacts = 0;

/* Every pair in contact now is in the list, and the library counted them. */
static void check_contacts(const tg_sim *sim, long step)
{
    load_positions(sim, 1);
    gridsearch(-1.0, &ref);
    long sb, only_ref, only_lib;
    list_keys(sim, &lib, &sb);
    set_diff(&ref, &lib, &only_ref, &only_lib);
    contact_steps++;
    total_contacts += (long)ref.n;
    if ((long)ref.n > max_contacts) max_contacts = (long)ref.n;
    if (only_ref != 0 || sim->contacts != (int)ref.n) {
        char what[160];
        snprintf(what, sizeof what,
                 "step %ld: %ld contacts missing from the list; library counts %d of %zu", step,
                 only_ref, sim->contacts, ref.n);
        CHECK(what, 0);
        contact_fail++;
    }
}

int main(void)
{
    tg_error err;
    tg_material m = tg_material_paper();
    tg_sim_params par = tg_sim_params_default();
    par.gravity[2] = 0.0;
    par.dt = 1e-4;
    par.threads = 1; /* 2 threads in phase 2 only: cheap on a loaded machine */
    tg_sim *sim;
    if (tg_sim_create(&par, &sim, &err) != TG_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    int mat = tg_sim_add_material(sim, &m);
    int sh_sphere[N_RADII], sh_rod[2];
    for (int k = 0; k < N_RADII; k++) {
        tg_shape *s;
        if (tg_shape_create("sphere", 0.005 + 0.01 * k / (N_RADII - 1), m.density, &s, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        sh_sphere[k] = tg_sim_add_shape(sim, s);
    }
    const double rod_r[2] = {0.006, 0.012};
    for (int k = 0; k < 2; k++) {
        tg_shape *s;
        if (tg_shape_create("rod(3)", rod_r[k], m.density, &s, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        sh_rod[k] = tg_sim_add_shape(sim, s);
    }
    rmax_all = 0.015;

    /* Random placement without overlap (rejection on the test's own grid
     * of 0.03 m cells); rods first. */
    enum { GC = 27 };
    static int ghead[GC * GC * GC], gnext[N_SPH];
    for (int c = 0; c < GC * GC * GC; c++) ghead[c] = -1;
    int placed = 0, nbody = 0;
    for (int b = 0; b < N_ROD + N_SINGLE; b++) {
        int is_rod = b < N_ROD;
        int shape = is_rod ? sh_rod[b % 2] : sh_sphere[splitmix64(&rng_state) % N_RADII];
        const tg_shape *sh = sim->shapes[shape];
        for (int attempt = 0;; attempt++) {
            if (attempt > 100000) {
                fprintf(stderr, "placement failed\n");
                return 1;
            }
            double c[3] = {urand(0.05, BOX - 0.05), urand(0.05, BOX - 0.05),
                           urand(0.05, BOX - 0.05)};
            tg_quat q = {1, 0, 0, 0};
            if (is_rod)
                q = quat_normalize((tg_quat){urand(-1, 1), urand(-1, 1), urand(-1, 1), urand(-1, 1)});
            double e[ROD_LEN][3];
            int clash = 0;
            for (int k = 0; k < sh->n && !clash; k++) {
                tg_vec3 r = quat_rotate(q, v3(sh->pos[3 * k], sh->pos[3 * k + 1], sh->pos[3 * k + 2]));
                e[k][0] = c[0] + r.x; e[k][1] = c[1] + r.y; e[k][2] = c[2] + r.z;
                int ci[3];
                for (int d = 0; d < 3; d++) ci[d] = (int)(e[k][d] / (BOX / GC));
                for (int z = ci[2] - 1; z <= ci[2] + 1 && !clash; z++)
                    for (int y = ci[1] - 1; y <= ci[1] + 1 && !clash; y++)
                        for (int x = ci[0] - 1; x <= ci[0] + 1 && !clash; x++) {
                            if (x < 0 || y < 0 || z < 0 || x >= GC || y >= GC || z >= GC) continue;
                            for (int o = ghead[(z * GC + y) * GC + x]; o >= 0; o = gnext[o]) {
                                double dx = px[o] - e[k][0], dy = py[o] - e[k][1], dz = pz[o] - e[k][2];
                                double rs = ref_rad[o] + sh->rad[k];
                                if (dx * dx + dy * dy + dz * dz < rs * rs) { clash = 1; break; }
                            }
                        }
            }
            if (clash)
                continue;
            double qq[4] = {q.w, q.x, q.y, q.z};
            double v[3] = {urand(-1, 1), urand(-1, 1), urand(-1, 1)};
            double w[3] = {0, 0, 0};
            if (is_rod)
                for (int d = 0; d < 3; d++) w[d] = urand(-20, 20);
            uint32_t first_pid = sim->next_pid;
            int64_t bid = tg_sim_add_body(sim, shape, mat, c, qq, v, w);
            if (bid < 0) {
                fprintf(stderr, "add_body failed\n");
                return 1;
            }
            for (int k = 0; k < sh->n; k++) {
                int p = (int)(first_pid + (uint32_t)k);
                ref_body[p] = (int)bid;
                ref_rad[p] = sh->rad[k];
                px[p] = e[k][0]; py[p] = e[k][1]; pz[p] = e[k][2];
                int ci[3];
                for (int d = 0; d < 3; d++) ci[d] = (int)(e[k][d] / (BOX / GC));
                int cell = (ci[2] * GC + ci[1]) * GC + ci[0];
                gnext[p] = ghead[cell];
                ghead[cell] = p;
                placed++;
            }
            nbody++;
            break;
        }
    }
    CHECK("10,000 spheres placed", placed == N_SPH && (int)sim->next_pid == N_SPH);

    /* Phase 1: free motion, natural rebuilds, contact check at every step. */
    long rb = 0, step = 0, natural = 0;
    double skin = 0;
    for (; step < 200; step++) {
        if (tg_sim_step(sim, 1, &err) != TG_OK) {
            fprintf(stderr, "step: %s\n", err.msg);
            return 1;
        }
        if (step == 0) {
            skin = sim->par.skin;
            printf("skin %.6g m, list cut r_i + r_j + skin\n", skin);
            CHECK_REL("default skin = 0.2 * largest radius", skin, 0.2 * 0.015, 1e-15);
        }
        if (sim->rebuilds != rb) {
            char when[64];
            snprintf(when, sizeof when, "step %ld, rebuild %ld (%s)", step + 1, sim->rebuilds,
                     step == 0 ? "first" : "natural");
            if (step > 0) {
                natural += sim->rebuilds - rb;
                /* a rebuild in this step: the positions at rebuild are the current ones */
                const tg_spheres *S = &sim->s;
                int same = 1;
                for (int i = 0; i < S->n; i++)
                    if (S->x0[i] != S->kin[i].x || S->y0[i] != S->kin[i].y || S->z0[i] != S->kin[i].z)
                        same = 0;
                if (!same)
                    CHECK("rebuild positions are the current ones", same);
            }
            check_list(sim, when, 0);
            rb = sim->rebuilds;
        }
        check_contacts(sim, step + 1);
    }
    printf("phase 1: %ld steps, %ld natural rebuilds\n", step, natural);
    CHECK("several natural rebuilds in phase 1", natural >= 10);

    /* Phase 2: forced rebuilds at arbitrary moments, with 2 threads (the
     * list is built in parallel). */
    sim->par.threads = 2;
    for (int k = 0; k < 3; k++) {
        tg_sim_request_rebuild(sim);
        long before = sim->rebuilds;
        tg_sim_step(sim, 1, &err);
        step++;
        char when[64];
        snprintf(when, sizeof when, "step %ld, forced rebuild %d", step, k + 1);
        CHECK("tg_sim_request_rebuild rebuilds once", sim->rebuilds == before + 1);
        check_list(sim, when, k == 0);
        check_contacts(sim, step);
        rb = sim->rebuilds;
        for (int s = 0; s < 7; s++) {
            tg_sim_step(sim, 1, &err);
            step++;
            if (sim->rebuilds != rb) {
                snprintf(when, sizeof when, "step %ld, rebuild %ld (natural)", step, sim->rebuilds);
                check_list(sim, when, 0);
                rb = sim->rebuilds;
            }
            check_contacts(sim, step);
        }
    }

    sim->par.threads = 1;

    /* Phase 3: three clusters jump 2 m out of the cloud in one step, so the
     * bounding box grows and the grid must coarsen its cells. */
    double cell_before = sim->g.cell;
    for (int k = 0; k < 3; k++) {
        double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
        v[k] = 2.0 / par.dt;
        tg_sim_body_set_velocity(sim, k, v, w);
    }
    tg_sim_step(sim, 1, &err);
    step++;
    for (int k = 0; k < 3; k++) {
        double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
        tg_sim_body_set_velocity(sim, k, v, w);
    }
    printf("grid cell %.4g m before the jump, %.4g m after (%ld cells for %d spheres)\n",
           cell_before, sim->g.cell, sim->g.ncells, sim->s.n);
    CHECK("a sparse cloud coarsens the grid cells", sim->g.cell > 1.2 * cell_before);
    check_list(sim, "after the jump (coarse cells)", 1);
    check_contacts(sim, step);
    rb = sim->rebuilds;
    for (int s = 0; s < 20; s++) {
        tg_sim_step(sim, 1, &err);
        step++;
        if (sim->rebuilds != rb) {
            char when[64];
            snprintf(when, sizeof when, "step %ld, rebuild %ld (coarse cells)", step, sim->rebuilds);
            check_list(sim, when, 0);
            rb = sim->rebuilds;
        }
        check_contacts(sim, step);
    }
    tg_sim_request_rebuild(sim);
    tg_sim_step(sim, 1, &err);
    step++;
    check_list(sim, "forced rebuild, coarse cells", 0);
    check_contacts(sim, step);

    printf("%d list checks (%ld failed), pairs per list %ld..%ld\n", n_list_checks, list_fail,
           min_pairs, max_pairs);
    printf("%ld contact checks (%ld failed), contacts per step up to %ld, %ld in all\n",
           contact_steps, contact_fail, max_contacts, total_contacts);
    CHECK("every list equals its reference", list_fail == 0 && n_list_checks >= 15);
    CHECK("every contact of every step is in the list", contact_fail == 0);
    CHECK("contacts did occur", total_contacts > 1000);
    tg_sim_free(sim);
    free(ref.k);
    free(lib.k);
    free(ref2.k);
    return check_done();
}
