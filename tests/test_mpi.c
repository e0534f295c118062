/* test_mpi: a bed stepped on MPI ranks ends bit for bit where one process
 * ends (src/step/ranks.c). Built with the MPI build only (make test-mpi);
 * run as mpirun -np N test_mpi THREADS.
 *
 * The bed: a box of 0.8 m x 0.8 m with plane walls (floor and four sides)
 * and 426 bodies, u(2:6,90) and z(3:4,90) clusters and spheres of 15 mm
 * in pairs (1,924 spheres) of the paper's material but E = 10 MPa and a
 * restitution of 0.3, placed on a lattice 20 layers high (about 4 m) with
 * random turns, velocities of 3 m/s down give or take 0.5 m/s, and spins
 * of up to 5 rad/s (a fixed stream), under gravity, at dt = 5e-5 s for
 * 5,000 steps (0.25 s): the lower layers pile up on the floor, and all the
 * bodies fall through the ranks' slabs, which move with them.
 *
 * Rank 0 steps the same bed alone (no ranks) as the reference, 100 steps
 * at a time (the same steps: a call's steps change nothing), and it must
 * have had pairs and walls in contact (at least 20 of each at once).
 * Asserted: the hash of every body's state in id order (position, velocity,
 * orientation, angular momentum, force and torque: tg_ranks_body_hash)
 * equals the reference's, exactly; at more than one rank, bodies changed
 * rank and ghosts were exchanged (so the test crossed slab boundaries);
 * the sum of the bodies held equals the bodies of the bed. The counts per
 * step (ghost spheres, bytes and messages) are printed.
 */
#include "check.h"
#include "core/comm.h"
#include "step/ranks.h"
#include "step/sim.h"
#include "tangle.h"
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

#define NSTEPS 5000
#define NLAYER 20

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return *s >> 11;
}
static double uni(uint64_t *s) { return (double)lcg(s) / 9007199254740992.0; }

static tg_sim *make_bed(int threads)
{
    tg_sim_params p = tg_sim_params_default();
    p.dt = 5e-5;
    p.threads = threads;
    tg_sim *sim = NULL;
    tg_error err = {0};
    if (tg_sim_create(&p, &sim, &err) != TG_OK)
        return NULL;
    tg_material m = tg_material_paper();
    m.E = 1e7;
    m.e = 0.3; /* a pile, not a bouncing gas */
    const int mat = tg_sim_add_material(sim, &m);
    const char *spec[3] = {"u(2:6,90)", "z(3:4,90)", "sphere"};
    for (int k = 0; k < 3; k++) {
        tg_shape *sh = NULL;
        if (tg_shape_create(spec[k], 0.015, m.density, &sh, &err) != TG_OK)
            return NULL;
        tg_sim_add_shape(sim, sh);
    }
    double reach = 0.0;
    for (int k = 0; k < 3; k++)
        reach = sim->shapes[k]->bound_radius > reach ? sim->shapes[k]->bound_radius : reach;
    const double L = 0.8, gap = 2 * reach + 0.01;
    const double pts[5][3] = {{0, 0, 0}, {-L / 2, 0, 0}, {L / 2, 0, 0}, {0, -L / 2, 0}, {0, L / 2, 0}};
    const double nrm[5][3] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    for (int w = 0; w < 5; w++)
        tg_sim_add_plane(sim, pts[w], nrm[w], mat);
    uint64_t seed = 1;
    /* a lattice of bounding spheres 1 cm apart, NLAYER layers: clusters
     * and pairs of spheres in turn */
    const int per = (int)((L - 2 * reach) / gap) + 1;
    int n = 0;
    for (int layer = 0; layer < NLAYER; layer++)
        for (int i = 0; i < per; i++)
            for (int j = 0; j < per; j++, n++) {
                const double c[3] = {-L / 2 + reach + 0.002 + gap * i,
                                     -L / 2 + reach + 0.002 + gap * j, reach + 0.01 + gap * layer};
                const int kind = n % 3;
                double q[4] = {uni(&seed) - 0.5, uni(&seed) - 0.5, uni(&seed) - 0.5,
                               uni(&seed) - 0.5};
                double v[3] = {uni(&seed) - 0.5, uni(&seed) - 0.5, uni(&seed) - 3.5};
                double w[3] = {10 * (uni(&seed) - 0.5), 10 * (uni(&seed) - 0.5),
                               10 * (uni(&seed) - 0.5)};
                if (kind < 2) {
                    tg_sim_add_body(sim, kind, mat, c, q, v, w);
                } else { /* two spheres side by side */
                    const double a[3] = {c[0] - 0.017, c[1], c[2]}, b[3] = {c[0] + 0.017, c[1], c[2]};
                    tg_sim_add_body(sim, 2, mat, a, q, v, w);
                    tg_sim_add_body(sim, 2, mat, b, q, v, w);
                }
            }
    return sim;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const int threads = argc > 1 ? atoi(argv[1]) : 1;
    tg_comm *comm = tg_comm_world();
    const int me = tg_comm_rank(comm), np = tg_comm_size(comm);
    setvbuf(stdout, NULL, _IOLBF, 0);
    tg_error err = {0};
    uint64_t href = 0;
    int nbodies = 0;
    if (me == 0) {
        tg_sim *ref = make_bed(threads);
        CHECK("the reference bed", ref != NULL);
        if (ref) {
            nbodies = tg_sim_body_count(ref);
            tg_status st = TG_OK;
            int pairs = 0, walls = 0; /* the most contacts at once */
            for (int k = 0; k < NSTEPS / 100 && st == TG_OK; k++) {
                st = tg_sim_step(ref, 100, &err);
                pairs = ref->contacts > pairs ? ref->contacts : pairs;
                walls = ref->wall_contacts > walls ? ref->wall_contacts : walls;
            }
            printf("     one process: at most %d pair and %d wall contacts at once\n", pairs,
                   walls);
            CHECK_ABS("the reference: tg_sim_step status", st, TG_OK, 0);
            CHECK("the reference had pair contacts (>= 20 at once)", pairs >= 20);
            CHECK("the reference had wall contacts (>= 20 at once)", walls >= 20);
            href = tg_ranks_body_hash(ref);
            tg_sim_free(ref);
        }
    }
    tg_sim *sim = make_bed(threads);
    int ok = sim && tg_ranks_use(sim, comm) == 0;
    tg_status st = ok ? tg_sim_step(sim, NSTEPS, &err) : TG_ENOMEM;
    if (st != TG_OK)
        printf("rank %d: %s\n", me, err.msg);
    const uint64_t h = ok ? tg_ranks_body_hash(sim) : 0;
    tg_ranks_counts c;
    tg_ranks_get_counts(sim, &c);
    tg_comm_counts cc;
    tg_comm_get_counts(comm, &cc);
    int64_t held = 0, mine = 0;
    for (int b = 0; ok && b < sim->b.n; b++)
        mine += !sim->b.ghost[b];
    held = mine;
    tg_comm_sum_long(comm, &held, 1);
    double mig = c.migrated, ghosts = c.ghost_spheres;
    tg_comm_max(comm, &mig, 1);
    tg_comm_max(comm, &ghosts, 1);
    printf("     rank %d of %d, %d thread(s): %lld bodies own, per step %.0f spheres own, "
           "%.0f ghost spheres; %.0f messages, %.0f kB sent per step; %ld rebuilds, %.0f "
           "bodies moved away\n",
           me, np, threads, (long long)mine, c.owned_spheres / (c.steps ? c.steps : 1),
           c.ghost_spheres / (c.steps ? c.steps : 1), (double)cc.messages / NSTEPS,
           cc.bytes / NSTEPS / 1e3, c.rebuilds, c.migrated);
    if (me == 0) {
        printf("     %d ranks: hash %016llx, one process %016llx\n", np, (unsigned long long)h,
               (unsigned long long)href);
        CHECK_ABS("ranks: tg_sim_step status", st, TG_OK, 0);
        CHECK("the state on ranks == one process's, bit for bit", h == href && h != 0);
        CHECK_ABS("bodies held over the ranks == the bed's", (double)held, nbodies, 0);
        if (np > 1) {
            CHECK("bodies changed rank", mig > 0);
            CHECK("ghosts were exchanged", ghosts > 0);
        }
    }
    tg_sim_free(sim);
    tg_comm_free(comm);
    int fails = me == 0 ? check_done() : 0;
    MPI_Finalize();
    return fails;
}
