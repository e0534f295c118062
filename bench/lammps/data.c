/* data.c: a settled tangle bed as a LAMMPS data file, for the comparison
 * with LAMMPS on the same bed (bench/lammps/run.sh, docs/performance.md
 * "Against LAMMPS on this machine").
 *
 *   data STATE OUT.data OUT.vars
 *
 * STATE is a tangle checkpoint (tangle_bench --list). OUT.data gets every
 * sphere, its velocity and spin: for a bed of single spheres as atom_style
 * sphere (id, type, diameter, density, position), for clusters as
 * atom_style hybrid sphere molecular (id, type, position, diameter,
 * density, molecule: the cluster, for fix rigid/small). OUT.vars gets the
 * vessel (the profile wall: shutter, cone, cylinder), the material, the
 * step, the skin and the sizes as LAMMPS `variable` lines, so that the
 * input scripts build the same walls and force law.
 * The LAMMPS atom ids are the spheres' pids + 1 and the molecule ids the
 * bodies' ids + 1 (LAMMPS ids start at 1).
 */
#include "bed/run.h"
#include "io/run_files.h"
#include "step/sim.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: data STATE OUT.data OUT.vars\n");
        return 2;
    }
    tg_run *run;
    tg_error err;
    if (tg_run_load(argv[1], NULL, &run, &err) != TG_OK) {
        fprintf(stderr, "data: %s\n", err.msg);
        return 1;
    }
    const tg_sim *sim = tg_run_sim(run);
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    const int clusters = S->n != B->n; /* bodies of several spheres: molecules */
    const tg_wall *prof = NULL;
    for (int w = 0; w < sim->nwalls; w++)
        if (sim->walls[w].type == TG_WALL_PROFILE && sim->walls[w].npts == 4)
            prof = &sim->walls[w];
    /* the vessel of run.c: (0, 0) (r_out, 0) (R, z_cone) (R, z_top) */
    if (!prof || prof->r[0] != 0.0 || prof->z[0] != 0.0 || prof->z[1] != 0.0 ||
        prof->r[2] != prof->r[3]) {
        fprintf(stderr, "data: %s: no vessel of shutter, cone and cylinder\n", argv[1]);
        return 1;
    }
    double ztop = prof->z[3], rmax = 0;
    for (int s = 0; s < S->n; s++) {
        ztop = fmax(ztop, S->kin[s].z);
        rmax = fmax(rmax, S->rad[s]);
    }
    FILE *f = fopen(argv[2], "w");
    if (!f) {
        perror(argv[2]);
        return 1;
    }
    const double R = prof->r[2], pad = 4 * rmax;
    fprintf(f, "tangle state %s, t = %.9g s\n\n%d atoms\n1 atom types\n\n", argv[1], sim->t, S->n);
    fprintf(f, "%.9g %.9g xlo xhi\n%.9g %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms # %s\n\n",
            -R - pad, R + pad, -R - pad, R + pad, -pad, ztop + pad,
            clusters ? "hybrid" : "sphere");
    /* each sphere's density makes its body's spheres weigh the body's mass
     * (tangle integrates the union of a cluster's spheres, which may
     * overlap; a body's spheres have one radius in every bench scene) */
    for (int b = 0; b < B->n; b++) {
        const int n = sim->shapes[B->shape[b]]->n;
        for (int k = 0; k < n; k++) {
            const int s = B->sph_of[B->first[b] + k];
            const double d = 2 * S->rad[s];
            const double rho = B->mass[b] / (n * 3.14159265358979323846 / 6 * d * d * d);
            const tg_sphkin *c = &S->kin[s];
            if (clusters)
                fprintf(f, "%lu 1 %.17g %.17g %.17g %.17g %.17g %lld\n", (unsigned long)S->pid[s] + 1,
                        c->x, c->y, c->z, d, rho, (long long)B->id[b] + 1);
            else
                fprintf(f, "%lu 1 %.17g %.17g %.17g %.17g %.17g 0 0 0\n", (unsigned long)S->pid[s] + 1,
                        d, rho, c->x, c->y, c->z);
        }
    }
    fprintf(f, "\nVelocities\n\n");
    for (int s = 0; s < S->n; s++) {
        const tg_sphkin *c = &S->kin[s];
        fprintf(f, "%lu %.17g %.17g %.17g %.17g %.17g %.17g\n", (unsigned long)S->pid[s] + 1, c->vx,
                c->vy, c->vz, c->wx, c->wy, c->wz);
    }
    if (fclose(f)) {
        perror(argv[2]);
        return 1;
    }
    f = fopen(argv[3], "w");
    if (!f) {
        perror(argv[3]);
        return 1;
    }
    const tg_material *m = &sim->mat[S->mat[0]];
    const tg_material *mw = &sim->mat[prof->mat];
    fprintf(f, "# written by bench/lammps/data.c from %s\n", argv[1]);
    fprintf(f, "variable R equal %.17g\nvariable r_out equal %.17g\n", R, prof->r[1]);
    fprintf(f, "variable z_cone equal %.17g\nvariable z_top equal %.17g\n", prof->z[2], prof->z[3]);
    fprintf(f, "variable E equal %.17g\nvariable nu equal %.17g\nvariable e equal %.17g\n"
               "variable mu equal %.17g\n",
            m->E, m->nu, m->e, m->mu);
    fprintf(f, "variable Ew equal %.17g\nvariable nuw equal %.17g\nvariable ew equal %.17g\n"
               "variable muw equal %.17g\n",
            mw->E, mw->nu, mw->e, mw->mu);
    fprintf(f, "variable dt equal %.17g\nvariable skin equal %.17g\n", sim->par.dt, sim->par.skin);
    fprintf(f, "variable g equal %.17g\n", -sim->par.gravity[2]);
    /* fix rigid/small wants a whole body within the ghost cutoff */
    double bound = 0;
    for (int k = 0; k < sim->nshapes; k++)
        bound = fmax(bound, sim->shapes[k]->bound_radius);
    fprintf(f, "variable d equal %.17g\nvariable rho equal %.17g\n", 2 * rmax, m->density);
    fprintf(f, "variable ghost equal %.17g\n", 2 * (bound + rmax) + sim->par.skin);
    if (fclose(f)) {
        perror(argv[3]);
        return 1;
    }
    printf("data: %d spheres of R = %g m, vessel R = %g m, cone to z = %g m, outlet r = %g m\n",
           S->n, rmax, R, prof->z[2], prof->r[1]);
    tg_run_free(run);
    return 0;
}
