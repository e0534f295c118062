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
#include <stdio.h>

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
    int overlapping;     /* 1 if some spheres overlap */
    double rel_error;    /* bound on the relative error of the volume and of the
                            inertia tensor's entries relative to its trace;
                            0 where exact (no overlap, or pairwise only) */
    double bound_radius; /* largest |centre| + radius: a bounding sphere */
    int *chain;          /* the n sphere indices in chain order, end to end: u and z
                            from one arm's tip to the other's, else as given; the
                            entanglement measure's polygon (docs/model.md) */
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
    /* Tuning: how the step computes, never what. Results are the same bits
     * whatever these say (tests/test_determinism.c checks it); 0, the
     * default, is the fastest. */
    int simd_cap;       /* the pair pass's and the advance lanes' widest
                           instruction set: 0 what the processor has, 1 the
                           baseline, 3 x86-64-v3 (AVX2) at most, 4 x86-64-v4 */
    int block_pairs;    /* pairs per block of the force pass at most: 0 for
                           2048; 8 to 2047 (small blocks put even a small
                           bed's records in rings) */
    int cuts;           /* the force pass's ranges cut among the threads: 0 by
                           their pace, 1 evenly, 2 at random at every step */
    int scalar_advance; /* 1: every body's first half step the scalar way,
                           none in vector lanes */
} tg_sim_params;

tg_sim_params tg_sim_params_default(void);
/* Sets the tuning field that a variable of the environment names from its
 * value: TG_SIMD = 0, 3 or 4 (simd_cap: the baseline, or at most that
 * level), TG_BLOCK_PAIRS = n (block_pairs), TG_CUTS = even or jitter (cuts),
 * TG_LANES = 0 (scalar_advance). The library reads no environment: the
 * tangle program and the tests hand these on. Returns 1 if name is one of
 * them, else 0 (p unchanged). */
int tg_sim_params_tune(tg_sim_params *p, const char *name, const char *value);
/* Gives sim p's tuning fields, before its first step or between steps. */
void tg_sim_tune(tg_sim *sim, const tg_sim_params *p);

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

/* From now on, keep each sphere's wall-contact forces, so that
 * tg_sim_wall_forces can report them. Returns 0, or -1 without memory. */
int tg_sim_record_wall_forces(tg_sim *sim);
/* Total force each wall feels from the spheres (3 per wall), as of the last
 * force evaluation; zeros unless recording is on. */
void tg_sim_wall_forces(const tg_sim *sim, double *out);

/* Removes a body (by current index) at the next rebuild, which it forces. */
void tg_sim_remove_body(tg_sim *sim, int index);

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

/* Seconds spent so far in each part of the step; returns how many parts. */
int tg_sim_get_profile(const tg_sim *sim, double *seconds, const char **names, int max);

/* FNV-1a hash of the whole dynamic state (bodies, spheres in their order,
 * contact histories): equal hashes mean bitwise equal states. */
uint64_t tg_sim_state_hash(const tg_sim *sim);
/* The instruction set the pair pass runs with: "x86-64-v4", "x86-64-v3" or
 * "baseline" (the widest the processor has; the environment variable
 * TG_SIMD = 0 or 3 caps it when the simulation is created). */
const char *tg_sim_simd_name(const tg_sim *sim);


/* ---- case files ---------------------------------------------------------- */

#define TG_MAX_SHAPES 8

/* Everything a run needs, read from an INI case file (docs/case-files.md).
 * The table in config.c lists every key with its range and default. */
typedef struct tg_case {
    char path[1024];         /* the file it came from */
    /* [run] */
    char name[128];
    long seed;
    double end_time;         /* s, counted from the start of filling */
    int threads;
    double output_interval;  /* s between time-series rows */
    double snapshot_interval;/* s between VTK snapshots, 0: none */
    double checkpoint_interval; /* s of simulated time between checkpoints, 0: none */
    double progress_interval;   /* s of wall time between progress lines */
    /* [time] */
    double dt;
    double skin_factor;      /* skin / element radius */
    double max_dt_rayleigh;  /* dt must not exceed this fraction of the Rayleigh time */
    /* [material], [wall] */
    tg_material particle, wall;
    /* [vessel] */
    double bed_diameter, bed_height, cone_angle_deg, outlet_diameter, remove_depth;
    /* [particles] */
    int nshapes;
    char shape[TG_MAX_SHAPES][256];
    double fraction[TG_MAX_SHAPES];
    double radius;
    int count;
    /* [fill] */
    int fill_follow;         /* 0: fixed entrance at the top, 1: follows the bed */
    double drop_height;      /* follow: gap between the bed top and the region */
    double region_height;    /* height of the insertion region */
    int batch;               /* clusters per batch (0: as many as fit) */
    double fill_interval;    /* s between batches */
    double insert_speed;     /* initial downward speed of inserted clusters */
    int max_attempts;        /* placement tries per cluster */
    /* [settle] */
    double rest_speed;       /* m/s */
    double hold_time;        /* s */
    double settle_max_time;  /* s after the fill ends */
    /* [discharge] */
    double arch_time;        /* s with nothing leaving before an arch is declared */
    double discharge_max_time; /* s after opening that end the run, 0: none */
    int layers;              /* horizontal layers of the settled bed, for colouring */
    /* [health] */
    double max_overlap;      /* of the radius */
    double max_speed;        /* m/s */
} tg_case;

/* Reads and validates a case file, then applies overrides "section.key=value"
 * (each key at most once; an override wins over the file's line). path NULL
 * reads the embedded default case (cases/quick.ini). The file may give each
 * key once, and the file or an override must give [particles] count
 * (docs/case-files.md). On error the message names the file, line, key and
 * allowed range. */
tg_status tg_case_load(const char *path, int noverrides, char **overrides, tg_case *out,
                       tg_error *err);
/* Lists every case key with its default and range. */
#include <stdio.h>
void tg_case_print_keys(FILE *f);
/* The text of the embedded default case. */
const char *tg_case_default_text(void);
/* The case as a case file: every key of the table, in its order, with the
 * value the case has (numbers to 17 digits: read back, it gives the same
 * case). A run writes it as case.ini in its folder. malloc'ed; NULL without
 * memory. */
char *tg_case_to_text(const tg_case *c);
/* FNV-1a 64 of that text without the keys that do not change the results
 * (run.threads, run.progress_interval, run.checkpoint_interval,
 * run.snapshot_interval): equal hashes, the same physics. 0 without memory. */
uint64_t tg_case_hash(const tg_case *c);

/* ---- runs: fill -> settle -> discharge (SPEC §1.7) -------------------------- */

typedef struct tg_run tg_run;

typedef enum { TG_PHASE_FILL = 0, TG_PHASE_SETTLE = 1, TG_PHASE_DISCHARGE = 2, TG_PHASE_DONE = 3 } tg_phase;

/* Builds the vessel and an empty bed for a validated case. outdir may be
 * NULL (no files written: tests). */
tg_status tg_run_create(const tg_case *c, const char *outdir, tg_run **out, tg_error *err);
/* Runs until the case's end (or until simulated time t_stop if t_stop > 0). */
tg_status tg_run_execute(tg_run *run, double t_stop, tg_error *err);
void tg_run_free(tg_run *run);
/* Opens the run in outdir from its checkpoint (outdir/checkpoint.bin) so
 * that tg_run_execute carries on exactly where it was written. */
tg_status tg_run_resume(const char *outdir, tg_run **out, tg_error *err);
/* ---- on MPI ranks (the MPI build: cmake -DTG_MPI=ON, make build-mpi) ---- */
typedef struct tg_comm tg_comm;
/* The world's ranks (MPI_COMM_WORLD, duplicated) once the program has
 * called MPI_Init; NULL before, and always in a build without MPI. */
tg_comm *tg_comm_world(void);
void tg_comm_free(tg_comm *c);
int tg_comm_rank(const tg_comm *c); /* 0 for NULL */
int tg_comm_size(const tg_comm *c); /* 1 for NULL */
/* Spreads a run just made by tg_run_create over the ranks of comm: every
 * rank makes the same run (rank 0 with the output folder, the others with
 * none: rank 0 alone writes) and then calls this and tg_run_execute alike.
 * The results are those of one process, bit for bit, at any rank count
 * (docs/architecture.md, "Across processes"). NULL comm: nothing. */
tg_status tg_run_use_ranks(tg_run *run, tg_comm *comm, tg_error *err);
/* tg_run_resume on the ranks of comm: rank 0 reads the bed, the others the
 * run's state, and rank 0 alone writes on; a checkpoint of any rank count
 * (or of one process) resumes at any other. */
tg_status tg_run_resume_ranks(const char *outdir, tg_comm *comm, tg_run **out, tg_error *err);
/* While *flag is non-zero the run writes a checkpoint and returns TG_OK at
 * the next step (signal handlers set it). */
#include <signal.h>
void tg_run_set_stop_flag(tg_run *run, volatile sig_atomic_t *flag);
/* 1 if the last tg_run_execute stopped on the flag. */
int tg_run_interrupted(const tg_run *run);
/* Prints where the wall time went (tangle run --profile): in this process,
 * i.e. since the resume for a run read from a checkpoint. */
void tg_run_print_profile(const tg_run *run, FILE *f);
/* Sets the OpenMP thread count for the rest of the run (0: default). */
void tg_run_set_threads(tg_run *run, int threads);
/* What a run has to say while it goes, as one line of text without its
 * newline: TG_LOG_PROGRESS, where it stands (every `every` seconds of wall
 * time; every <= 0: the case's run.progress_interval); TG_LOG_LAST, the same
 * line once more at the end; TG_LOG_NOTE, something to know (an insertion
 * batch that fell short). Without a receiver (the default) a run says
 * nothing. */
typedef enum { TG_LOG_PROGRESS, TG_LOG_LAST, TG_LOG_NOTE } tg_log_kind;
typedef void (*tg_log_fn)(void *user, tg_log_kind kind, const char *line);
void tg_run_set_log(tg_run *run, tg_log_fn fn, void *user, double every);
tg_sim *tg_run_sim(tg_run *run);
tg_phase tg_run_phase(const tg_run *run);
const char *tg_phase_name(tg_phase p);

typedef struct tg_run_counts {
    int inserted, resident, falling, removed, discharged;
    double inserted_mass, resident_mass, falling_mass, removed_mass, discharged_mass;
    double t_open;          /* s, -1 before opening */
    int arched;
    double max_overlap_fill;/* largest overlap / R seen while filling */
    double bed_height;      /* m above the outlet plane, at opening */
    double packing_fraction;/* away from the walls, at opening */
} tg_run_counts;
void tg_run_get_counts(const tg_run *run, tg_run_counts *out);

/* mkdir -p: 0, or -1 with errno set. */
int tg_mkdir_p(const char *dir);
/* Writes len bytes to path whole or not at all: a temporary name, fsync,
 * rename. */
tg_status tg_write_atomic(const char *path, const char *text, size_t len, tg_error *err);

/* ---- entanglement (docs/model.md, "Entanglement") ------------------------- */

typedef struct tg_entangle_stats {
    int clusters;    /* measured */
    int resident;    /* of them above the outlet plane (centre of mass z > 0) */
    long pairs;      /* entangled pairs among all measured */
    double mean;     /* mean count per resident cluster (0 if none) */
    double fraction; /* fraction of resident clusters entangled with at least one other */
} tg_entangle_stats;

/* Measures clusters given by their spheres' centres: cluster c is of shape
 * shapes[shape_of[c]], its centres at x[3 (first[c] + k)] for the shape's
 * spheres k = 0 .. n-1 in their order. count (nc entries, or NULL) gets
 * each cluster's number of partners. A cluster is resident when the mean of
 * its centres is above z = 0 (the centre of mass, for equal spheres). */
tg_status tg_entangle_measure(int nshapes, tg_shape *const *shapes, int nc, const int *shape_of,
                              const int *first, const double *x, int *count,
                              tg_entangle_stats *out, tg_error *err);

/* The same for the clusters of a run now (resident: centre of mass z > 0). */
tg_status tg_run_entanglement(tg_run *run, tg_entangle_stats *out, tg_error *err);

/* Inserts up to n clusters in the box region [z_lo, z_hi] of the vessel
 * (n <= 0: as many as fit). Returns the number placed; when fewer than asked,
 * *why says why. */
int tg_insert_batch(tg_run *run, int n, double z_lo, double z_hi, char *why, size_t whylen);

#ifdef __cplusplus
}
#endif
#endif
