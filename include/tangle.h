/* tangle.h: public API of tangle, a DEM simulator for rigid multi-sphere
 * clusters discharging from beds, hoppers and silos.
 *
 * Every public name starts with tg_. All quantities are SI. Functions that
 * can fail return a tg_status and fill a tg_error with a message a person can
 * act on; nothing is printed by the library itself.
 */
#ifndef TANGLE_H
#define TANGLE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TG_VERSION "0.1.0"

typedef enum tg_status {
    TG_OK = 0,
    TG_EINPUT = 2,   /* bad input: case file, shape, argument (SPEC §3: exit 2) */
    TG_ENOMEM = 3,   /* allocation failed */
    TG_EIO = 4,      /* reading or writing a file failed */
    TG_EHEALTH = 5,  /* numerical blow-up: NaN, runaway overlap or speed */
} tg_status;

typedef struct tg_error {
    tg_status code;
    char msg[1024];
} tg_error;

/* A contact material (SPEC §1.2). */
typedef struct tg_material {
    double E;       /* Young's modulus, Pa */
    double nu;      /* Poisson's ratio */
    double e;       /* coefficient of restitution, (0, 1] */
    double mu;      /* Coulomb friction coefficient */
    double density; /* kg/m^3 (walls: unused) */
} tg_material;

/* Table 1 of the paper, with the density SPEC §1.7 chooses. */
tg_material tg_material_paper(void);

/* ---- shapes ----------------------------------------------------------- */

/* A rigid cluster template. Sphere centres are in the principal body frame:
 * origin at the centre of mass, axes along the principal axes, moments
 * ascending. */
typedef struct tg_shape {
    char name[128];      /* the spec it was made from, e.g. "u(2:6,90)" */
    int n;               /* element spheres */
    double *pos;         /* 3n body-frame centres, m */
    double *rad;         /* n radii, m */
    double density;      /* kg/m^3 */
    double volume;       /* m^3, of the union of the spheres */
    double mass;         /* kg */
    double inertia[3];   /* principal moments, kg m^2, ascending */
    double com_input[3]; /* centre of mass in the frame the spheres were given in */
    double axes[9];      /* rows: principal axes in that input frame */
    int overlapping;     /* 1 if some spheres overlap (numerical integration used) */
    double rel_error;    /* bound on the relative error of volume and moments
                            (0 where exact) */
    double bound_radius; /* largest |centre| + radius: a bounding sphere */
} tg_shape;

/* Make a shape from a spec:
 *   sphere | rod(n) | u(a:b,beta_deg) | z(a:b,theta_deg) | file:PATH
 * `radius` is the element-sphere radius (ignored by file:, which carries its
 * own radii). */
tg_status tg_shape_create(const char *spec, double radius, double density,
                          tg_shape **out, tg_error *err);
/* Make a shape from explicit centres (3n, any frame) and radii. */
tg_status tg_shape_from_spheres(const char *name, int n, const double *centres,
                                const double *radii, double density,
                                tg_shape **out, tg_error *err);
void tg_shape_free(tg_shape *s);
/* Writes the cluster as VTK XML PolyData (one point per sphere, radius array). */
tg_status tg_shape_write_vtk(const tg_shape *s, const char *path, tg_error *err);

/* ---- simulation --------------------------------------------------------- */

typedef struct tg_sim tg_sim;

typedef struct tg_sim_params {
    double dt;          /* time step, s */
    double gravity[3];  /* m/s^2 */
    double skin;        /* Verlet skin, m; 0 picks 0.2 * largest radius */
    int threads;        /* OpenMP threads; 0 leaves the OpenMP default */
    int no_pull;        /* 1 (default): normal force clamped at zero */
} tg_sim_params;

tg_sim_params tg_sim_params_default(void);

tg_status tg_sim_create(const tg_sim_params *p, tg_sim **out, tg_error *err);
void tg_sim_free(tg_sim *sim);

/* Materials: returns an index >= 0, or -1 if the table is full. */
int tg_sim_add_material(tg_sim *sim, const tg_material *m);
/* Shapes: the sim takes ownership. Returns the shape index. */
int tg_sim_add_shape(tg_sim *sim, tg_shape *shape);

/* Adds a rigid body of a registered shape. q is (w, x, y, z) and need not be
 * normalised; omega is the world-frame angular velocity. Returns the body's
 * persistent id (>= 0), or -1 on allocation failure. */
int64_t tg_sim_add_body(tg_sim *sim, int shape, int material, const double pos[3],
                        const double q[4], const double vel[3], const double omega[3]);

/* Walls. Each returns a wall index >= 0, or -1. */
int tg_sim_add_plane(tg_sim *sim, const double point[3], const double normal[3], int material);
/* A surface of revolution about the z axis, given by its profile in the
 * (r, z) half-plane as a polyline of npts points. The polyline's ends are
 * free edges (rims). */
int tg_sim_add_profile(tg_sim *sim, int npts, const double *r, const double *z, int material);
/* Turns a wall on or off (e.g. the shutter). */
void tg_sim_wall_enable(tg_sim *sim, int wall, int on);

/* Advances nsteps steps. */
tg_status tg_sim_step(tg_sim *sim, long nsteps, tg_error *err);

double tg_sim_time(const tg_sim *sim);
int tg_sim_body_count(const tg_sim *sim);

/* Body state by current index (0 .. count-1; removal compacts the indices). */
typedef struct tg_body_state {
    int64_t id;
    int shape;
    double pos[3], vel[3], q[4], omega[3], angmom[3];
    double force[3], torque[3]; /* total contact force and torque of the last step */
} tg_body_state;
void tg_sim_body_get(const tg_sim *sim, int index, tg_body_state *out);
/* Overwrites a body's velocity and angular velocity (world frame). */
void tg_sim_body_set_velocity(tg_sim *sim, int index, const double vel[3], const double omega[3]);

/* Forces an immediate neighbour-list rebuild (with reordering) before the
 * next force evaluation. */
void tg_sim_request_rebuild(tg_sim *sim);

/* Diagnostics of the last step. */
typedef struct tg_sim_stats {
    long steps;
    long rebuilds;
    int contacts;          /* sphere-sphere pairs in contact */
    int wall_contacts;
    double max_overlap;    /* largest overlap / radius */
    double kinetic_energy; /* J, translational + rotational */
} tg_sim_stats;
void tg_sim_get_stats(const tg_sim *sim, tg_sim_stats *out);

#ifdef __cplusplus
}
#endif
#endif
