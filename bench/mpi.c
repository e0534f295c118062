/* bench/mpi.c: tangle_bench_mpi, a bed scene stepped on MPI ranks (make
 * bench-mpi; docs/performance.md, "On MPI ranks"). Built by the MPI build.
 *
 *   mpirun -np N tangle_bench_mpi STATE NAME [--steps S] [--threads T]
 *                                 [--stack K] [--warm W]
 *
 * STATE: a settled state of tangle_bench (its bench-cache checkpoints);
 * NAME: the scene's name in the lines printed. Every rank loads it; with
 * --stack K the bed is K beds, each in its own vessel, stacked along the
 * axis 1 m apart (the copies are the state's bodies moved up, their
 * contacts' springs begun anew: the same work, a little less at rest), so
 * that K = N gives each rank one bed (weak scaling). The bed is spread over
 * the ranks (tg_ranks_use), stepped W steps (default 200: the first
 * rebuilds send every body to its rank), then S timed steps (default 1000).
 *
 * Prints, on rank 0, the line of make bench with the ranks added:
 *   bench NAME spheres N threads T ranks R steps S wall_s W sphere_steps_per_s X
 * and for every rank its spheres and ghost spheres per step, the messages
 * and bytes it sent per step, and the seconds it spent in the ranks'
 * exchanges (waiting included) against the step's.
 */
#include "io/run_files.h"
#include "step/ranks.h"
#include "step/sim.h"
#include "tangle.h"
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Adds k - 1 copies of the bed above it, each in its own vessel (the
 * profile walls moved up); -1 if the bed has another kind of wall. */
static int stack(tg_sim *sim, int k)
{
    double top = 0.0;
    for (int w = 0; w < sim->nwalls; w++) {
        const tg_wall *W = &sim->walls[w];
        if (W->type != TG_WALL_PROFILE)
            return -1;
        for (int p = 0; p < W->npts; p++)
            top = W->z[p] > top ? W->z[p] : top;
    }
    const int nw = sim->nwalls, nb = sim->b.n;
    for (int c = 1; c < k; c++) {
        const double dz = c * (top + 1.0);
        for (int w = 0; w < nw; w++) {
            const tg_wall *W = &sim->walls[w];
            double *z = malloc((size_t)W->npts * sizeof *z);
            if (!z)
                return -1;
            for (int p = 0; p < W->npts; p++)
                z[p] = W->z[p] + dz;
            const int nwn = tg_sim_add_profile(sim, W->npts, W->r, z, W->mat);
            free(z);
            if (nwn < 0)
                return -1;
            sim->walls[nwn].first_seg = W->first_seg;
        }
        for (int b = 0; b < nb; b++) {
            tg_body_state s;
            tg_sim_body_get(sim, b, &s);
            s.pos[2] += dz;
            if (tg_sim_add_body(sim, sim->b.shape[b], sim->b.mat[b], s.pos, s.q, s.vel,
                                s.omega) < 0)
                return -1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    tg_comm *comm = tg_comm_world();
    const int me = tg_comm_rank(comm), np = tg_comm_size(comm);
    if (argc < 3) {
        if (me == 0)
            fprintf(stderr, "usage: mpirun -np N %s STATE NAME [--steps S] [--threads T] "
                            "[--stack K] [--warm W]\n", argv[0]);
        MPI_Finalize();
        return 2;
    }
    long steps = 1000, warm = 200;
    int threads = 1, k = 1;
    for (int a = 3; a + 1 < argc; a += 2) {
        if (!strcmp(argv[a], "--steps"))
            steps = atol(argv[a + 1]);
        else if (!strcmp(argv[a], "--threads"))
            threads = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--stack"))
            k = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--warm"))
            warm = atol(argv[a + 1]);
    }
    tg_run *run = NULL;
    tg_error err = {0};
    if (tg_run_load(argv[1], NULL, &run, &err) != TG_OK) {
        fprintf(stderr, "tangle_bench_mpi: %s\n", err.msg);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    tg_run_set_threads(run, threads);
    tg_sim *sim = tg_run_sim(run);
    if (k > 1 && stack(sim, k)) {
        fprintf(stderr, "tangle_bench_mpi: --stack: the bed's walls are not all profiles\n");
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    const int nsph = sim->s.n;
    /* spread at once: the first step's rebuild sends each body to its slab
     * (tg_ranks_use alone would keep the settled bed on rank 0 until a
     * rebuild came due) */
    tg_sim_request_rebuild(sim);
    if (tg_sim_use_ranks(sim, comm)) {
        fprintf(stderr, "tangle_bench_mpi: out of memory\n");
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    tg_status st = tg_sim_step(sim, warm, &err);
    tg_ranks_counts c0, c1;
    tg_comm_counts m0, m1;
    tg_ranks_get_counts(sim, &c0);
    tg_comm_get_counts(comm, &m0);
    MPI_Barrier(MPI_COMM_WORLD);
    const double w0 = MPI_Wtime();
    if (st == TG_OK)
        st = tg_sim_step(sim, steps, &err);
    const double w1 = MPI_Wtime();
    MPI_Barrier(MPI_COMM_WORLD);
    const double wall = MPI_Wtime() - w0, mine = w1 - w0;
    if (st != TG_OK) {
        fprintf(stderr, "tangle_bench_mpi: rank %d: %s\n", me, err.msg);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    tg_ranks_get_counts(sim, &c1);
    tg_comm_get_counts(comm, &m1);
    const double ns = (double)(c1.steps - c0.steps);
    for (int r = 0; r < np; r++) {
        if (r == me)
            printf("rank %s ranks %d rank %d threads %d spheres_per_step %.0f "
                   "ghost_spheres_per_step %.0f messages_per_step %.2f bytes_per_step %.0f "
                   "comm_s %.3f step_s %.3f rebuilds %ld\n",
                   argv[2], np, me, threads, (c1.owned_spheres - c0.owned_spheres) / ns,
                   (c1.ghost_spheres - c0.ghost_spheres) / ns,
                   (double)(m1.messages - m0.messages) / ns, (m1.bytes - m0.bytes) / ns,
                   m1.seconds - m0.seconds, mine, c1.rebuilds - c0.rebuilds);
        fflush(stdout);
        MPI_Barrier(MPI_COMM_WORLD);
    }
    if (me == 0)
        printf("bench %s spheres %d threads %d ranks %d steps %ld wall_s %.3f "
               "sphere_steps_per_s %.4g\n",
               argv[2], nsph, threads, np, steps, wall, (double)nsph * steps / wall);
    tg_run_free(run);
    tg_comm_free(comm);
    MPI_Finalize();
    return 0;
}
