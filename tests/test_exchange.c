/* test_exchange: bodies packed with all they carry and laid out again
 * (src/step/exchange.c) step on exactly as if they had never moved, the
 * ground on which a run spreads over MPI ranks.
 *
 * Two beds: the tests' own (tests/spawn_util.h: 100 u(2:6,90) clusters
 * filled into a 0.4 m vessel, settled and discharged), and 400 spheres in
 * it with a 0.12 m outlet. Under the sanitizers, the clusters' bed alone
 * and without the reversed keys (the same code, a third of the time;
 * smaller beds have too few contacts at t1 to test). Two runs
 * of each, at 2 threads, go to t1 = 0.9 s, with the pile in contact with
 * itself and the walls. There run A rebuilds its list as usual
 * (tg_sim_request_rebuild); in run B every body is packed into one of
 * three buffers (body b into buffer b mod 3, the last body first, so that
 * each buffer holds them out of order and every pair between two buffers
 * comes twice) with its index as its key, and B's bodies are replaced by
 * the unpacked ones. Both go on to t2 = 1.6 s.
 *
 * Asserted, for each bed: the state hash (tg_sim_state_hash: the bodies'
 * state and forces, the sphere ids, the wall histories, the list with its
 * springs and the late contacts' springs) of B equals A's at t2, exactly;
 * so do their bodies in bed. At t1 there were pairs in contact and spheres
 * with wall slots to carry over (at least 100 and 10 of the clusters, 300
 * and 30 of the spheres), so the springs and the slots are what is tested.
 * Two controls show that the test can fail: one pair's spring zeroed
 * before packing (a spring lost on the way) gives another hash at t2 in
 * both beds; the keys reversed (the bodies laid out in another order)
 * give another in the sphere bed, whose cells often hold two centres (the
 * key breaks such ties; a cluster is wider than a cell, so the clusters'
 * order is set by their cells nearly always and the control is not
 * asserted there).
 */
#include "check.h"
#include "spawn_util.h"
#include "step/exchange.h"
#include "step/sim.h"
#include "tangle.h"

static char base[2048], case_path[2200];

enum { NONE, REVERSED, DROP_ONE };

/* The bed: the tests' own (u(2:6,90)), or of spheres. */
static int spheres;

static tg_run *start(const char *name)
{
    const char *sets[] = {"run.threads=2", "run.checkpoint_interval=0",
                          spheres ? "particles.count=400" : "particles.count=100",
                          spheres ? "particles.shapes=sphere" : "particles.shapes=u(2:6,90)",
                          /* spheres would drain through the bed's 0.36 m before t1 */
                          spheres ? "vessel.outlet_diameter=0.12" : "vessel.outlet_diameter=0.36"};
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(case_path, 5, (char **)sets, &c, &err) != TG_OK) {
        printf("FAIL case: %s\n", err.msg);
        return NULL;
    }
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/%s-%s", base, spheres ? "spheres" : "u", name);
    tg_run *run = NULL;
    if (tg_run_create(&c, dir, &run, &err) != TG_OK) {
        printf("FAIL run: %s\n", err.msg);
        return NULL;
    }
    return run;
}

/* Packs every body of sim into three buffers and lays sim out from them;
 * how: NONE, or one of the controls. Returns the pairs in contact whose
 * springs go along, and in *near the spheres with wall slots. */
static int move_all(tg_sim *sim, int how, int *near)
{
    tg_xbuf buf[3] = {{0}, {0}, {0}};
    const int nb = sim->b.n;
    *near = sim->s.nnear;
    int springs = sim->late.n, zeroed = how != DROP_ONE;
    for (int p = 0; p < sim->p.n; p++)
        if (sim->p.touch[p]) {
            springs++;
            double *xi = sim->p.xi + 3 * (size_t)p;
            if (!zeroed && (xi[0] != 0.0 || xi[1] != 0.0 || xi[2] != 0.0)) {
                xi[0] = xi[1] = xi[2] = 0.0; /* as if lost on the way */
                zeroed = 1;
            }
        }
    for (int b = nb - 1; b >= 0; b--)
        if (tg_exchange_pack(sim, b, how == REVERSED ? nb - 1 - b : b, 0, &buf[b % 3])) {
            CHECK("packing: memory", 0);
            return 0;
        }
    int st = tg_exchange_unpack(sim, buf, 3);
    CHECK_ABS("tg_exchange_unpack status", st, 0, 0);
    for (int k = 0; k < 3; k++)
        tg_exchange_free(&buf[k]);
    return springs;
}

static uint64_t one(int how, const char *name, int *springs, int *near, int *inbed)
{
    tg_run *run = start(name);
    if (!run)
        return 0;
    tg_error err = {0};
    tg_status st = tg_run_execute(run, 0.9, &err);
    CHECK_ABS("run to t1 = 0.9 s: status", st, TG_OK, 0);
    tg_sim *sim = (tg_sim *)tg_run_sim(run);
    if (how < 0)
        tg_sim_request_rebuild(sim);
    else
        *springs = move_all(sim, how, near);
    st = tg_run_execute(run, 1.6, &err);
    if (st != TG_OK)
        printf("     %s\n", err.msg);
    CHECK_ABS("run to t2 = 1.6 s: status", st, TG_OK, 0);
    const uint64_t h = tg_sim_state_hash(tg_run_sim(run));
    *inbed = tg_sim_body_count(tg_run_sim(run));
    tg_run_free(run);
    return h;
}

/* One bed: in place against packed and laid out again, and the controls. */
static void bed(const char *label, int min_springs, int min_near)
{
    int springs = 0, near = 0, na = 0, nb = 0, x = 0, y = 0;
    char what[200];
    const uint64_t ha = one(-1, "a", &x, &y, &na);
    const uint64_t hb = one(NONE, "b", &springs, &near, &nb);
    printf("     %s, at t1: %d pairs in contact (their springs packed with both their "
           "bodies), %d spheres with wall slots\n", label, springs, near);
    printf("     %s, at t2: A %016llx, %d bodies; B (packed and laid out again) %016llx, %d\n",
           label, (unsigned long long)ha, na, (unsigned long long)hb, nb);
    snprintf(what, sizeof what, "%s: pairs in contact carried over at t1 (>= %d)", label,
             min_springs);
    CHECK(what, springs >= min_springs);
    snprintf(what, sizeof what, "%s: spheres with wall slots carried over at t1 (>= %d)", label,
             min_near);
    CHECK(what, near >= min_near);
    snprintf(what, sizeof what, "%s: state hash at t2, packed and laid out == rebuilt in place",
             label);
    CHECK(what, ha == hb && ha != 0);
    snprintf(what, sizeof what, "%s: bodies in bed at t2, packed == in place", label);
    CHECK_ABS(what, nb, na, 0);
    int nr = 0, nd = 0;
    const uint64_t hr = tg_sanitized() ? 0 : one(REVERSED, "reversed", &x, &y, &nr);
    const uint64_t hd = one(DROP_ONE, "dropped", &x, &y, &nd);
    printf("     %s, controls at t2: keys reversed %016llx%s, one spring zeroed %016llx\n", label,
           (unsigned long long)hr, tg_sanitized() ? " (not run)" : "", (unsigned long long)hd);
    /* the key breaks ties between bodies whose centres share a cell: in
     * the sphere bed (cells 2.2 radii wide) that is common; clusters are
     * wider than a cell, so their order is mostly set by their cells */
    if (spheres) {
        snprintf(what, sizeof what, "%s, control: the bodies in reversed key order give "
                 "another state", label);
        CHECK(what, hr != ha);
    }
    snprintf(what, sizeof what, "%s, control: one spring zeroed gives another state", label);
    CHECK(what, hd != ha);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (tg_make_tmpdir("tg_exchange", base, sizeof base) ||
        tg_write_test_case(base, case_path, sizeof case_path)) {
        CHECK("a working folder and the case file", 0);
        return check_done();
    }
    spheres = 0;
    bed("u(2:6,90)", 100, 10);
    spheres = 1;
    if (!tg_sanitized())
        bed("spheres", 300, 30);
    return check_done();
}
