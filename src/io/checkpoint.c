/* checkpoint.c: restart files that resume a run bit for bit.
 *
 * Format (docs/restart.md):
 *   "TANGLECK"  8 bytes magic
 *   uint32      format version (TG_CKPT_VERSION)
 *   uint32      0
 *   uint64      payload bytes
 *   payload     fields: uint32 name length, uint64 data length, name, data
 *   uint64      FNV-1a 64 of everything before it
 * All integers little-endian as the machine writes them (x86-64, aarch64).
 *
 * One table (fields() below) names every piece of state that the step
 * loop reads: the same table writes and reads, so nothing can be saved and
 * not restored. What can be rebuilt from the case (shapes, materials, walls'
 * geometry) is rebuilt; the case itself is saved whole.
 */
#include "core/hash.h"
#include "checkpoint.h"
#include "bed/insert.h"
#include "step/contact.h"
#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char magic[8] = {'T', 'A', 'N', 'G', 'L', 'E', 'C', 'K'};

/* A field is bytes at ptr, or (stride > 0) bytes / 8 doubles, one every
 * stride bytes from ptr: a component of the packed sphere values, which the
 * file holds as its own array, as it did before they were packed. */
typedef struct {
    const char *name;
    void *ptr;
    size_t bytes;
    size_t stride;
} field;


/* Run-level scalars saved as one block. */
typedef struct {
    int phase, inserted, removed, discharged, arched, settled_count, last_discharged;
    int pad;
    double inserted_mass, removed_mass, discharged_mass, next_batch, rest_since, t_fill_end;
    double t_open, t_last_exit, max_overlap_fill, bed_height, packing_fraction, next_output;
    double last_discharged_mass, last_output_time, wall_time, next_checkpoint, next_snapshot;
    long sphere_steps, ts_offset;
    int snapshots, settle_code; /* settle_code: 0 not yet, 1 at rest, 2 max time */
    uint64_t rng[4];
} run_block;

typedef struct {
    double t, max_overlap, skin;
    long step, rebuilds;
    int64_t next_bid;
    uint32_t next_pid;
    int need_rebuild, contacts, wall_contacts;
    int nb, ns, np, nwalls;
    int pair_ns;
    int nnear; /* spheres near a wall (version 3; 0 before, where the field was padding) */
} sim_block;

/* The list's part apart and its late contacts (version 4: sim.h, tg_late):
 * their counts. qns = -1: none in the file (before version 4), where the
 * whole list is in pair.* and loads as the part in contact. */
typedef struct {
    int nq, qns, nlate, pad;
} apart_counts;

/* The table: every field, pointing at live storage sized for nb, ns, np
 * (and ab's counts). */
static int fields(tg_run *run, sim_block *sb, run_block *rb, apart_counts *ab, int32_t *late_q,
                  double *late_xi, int32_t *wall_state, uint32_t ver, field *f)
{
    tg_sim *sim = run->sim;
    tg_bodies *B = &sim->b;
    tg_spheres *S = &sim->s;
    tg_pairs *P = &sim->p;
    size_t nb = (size_t)sb->nb, ns = (size_t)sb->ns, np = (size_t)sb->np;
    int k = 0;
#define FLD(nm, p, n) f[k++] = (field){nm, (void *)(p), (n) * sizeof *(p), 0}
#define KIN(nm, c) f[k++] = (field){nm, S->kin ? &S->kin->c : NULL, ns * sizeof(double), sizeof(tg_sphkin)}
    FLD("case", &run->c, 1);
    FLD("sim", sb, 1);
    /* the tuning fields from simd_cap on change nothing that is computed:
     * not state, not stored (a checkpoint resumes under the new process's) */
    f[k++] = (field){"params", &sim->par, offsetof(tg_sim_params, simd_cap), 0};
    FLD("run", rb, 1);
    FLD("clusters", run->cl, (size_t)run->c.count);
    if (ver >= 5) /* before: none measured, -1 */
        FLD("clusters.entangled", run->ent_settled, (size_t)run->c.count);
    FLD("walls", wall_state, 2 * (size_t)sb->nwalls);
    FLD("body.id", B->id, nb); FLD("body.shape", B->shape, nb); FLD("body.mat", B->mat, nb);
    FLD("body.mass", B->mass, nb); FLD("body.inertia", B->inertia, nb); FLD("body.pos", B->pos, nb);
    FLD("body.vel", B->vel, nb); FLD("body.q", B->q, nb); FLD("body.angmom", B->angmom, nb);
    FLD("body.force", B->force, nb); FLD("body.torque", B->torque, nb);
    FLD("sph.pid", S->pid, ns); FLD("sph.body", S->body, ns); FLD("sph.local", S->local, ns);
    FLD("sph.mat", S->mat, ns); FLD("sph.rad", S->rad, ns); FLD("sph.mass", S->mass, ns);
    KIN("sph.x", x); KIN("sph.y", y); KIN("sph.z", z);
    KIN("sph.vx", vx); KIN("sph.vy", vy); KIN("sph.vz", vz);
    KIN("sph.wx", wx); KIN("sph.wy", wy); KIN("sph.wz", wz);
    /* not stored: the spheres' contact forces and the pairs' force records
     * (the next step computes them before it reads them; version 1 files
     * hold them as sph.fx .. sph.tz and pair.rec, which are skipped); the
     * bodies' sums of them are */
    FLD("sph.x0", S->x0, ns); FLD("sph.y0", S->y0, ns); FLD("sph.z0", S->z0, ns);
    if (ver >= 3) { /* wall slots of the near-wall spheres only */
        size_t nn = (size_t)sb->nnear;
        FLD("sph.near", S->near, ns);
        FLD("near.wkey", S->wkey, nn * TG_WALL_SLOTS);
        FLD("near.wxi", S->wxi, nn * 3 * TG_WALL_SLOTS);
    } else { /* every sphere's */
        FLD("sph.wkey", S->wkey, ns * TG_WALL_SLOTS);
        FLD("sph.wxi", S->wxi, ns * 3 * TG_WALL_SLOTS);
    }
    size_t pns = (size_t)sb->pair_ns; /* the list's own sphere count */
    FLD("pair.start", P->start, pns + 1); FLD("pair.rstart", P->rstart, pns + 1);
    FLD("pair.i", P->i, np); FLD("pair.j", P->j, np); FLD("pair.jpid", P->jpid, np); FLD("pair.xi", P->xi, 3 * np);
    FLD("pair.touch", P->touch, np); FLD("pair.rlist", P->rlist, np);
    if (ab->qns >= 0) {
        tg_pairs *Q = &sim->q;
        size_t nq = (size_t)ab->nq, qns = (size_t)ab->qns, nl = (size_t)ab->nlate;
        FLD("apart", ab, 1);
        FLD("apart.start", Q->start, qns + 1); FLD("apart.rstart", Q->rstart, qns + 1);
        FLD("apart.i", Q->i, nq); FLD("apart.j", Q->j, nq); FLD("apart.jpid", Q->jpid, nq);
        FLD("apart.rlist", Q->rlist, nq);
        /* the late contacts in pair order, with their springs (tg_late_get) */
        FLD("late.pair", late_q, nl); FLD("late.xi", late_xi, 3 * nl);
    }
#undef KIN
#undef FLD
    return k;
}
#define MAX_FIELDS 64

/* One scalar of the simulation's or the run's record (sim_block,
 * run_block): where it lies in the record and the live field it is copied
 * from at writing and, where back, to at reading. One table serves both
 * directions. */
typedef struct {
    size_t off, size;
    void *live;
    int back; /* 0: written only (checked at reading, or made again) */
} slot;
/* the record's field and the live one must be of one size (else a negative
 * array size stops the build) */
#define SLOT(blk, f, lv, bk)                                                                  \
    (slot){offsetof(blk, f),                                                                  \
           sizeof(lv) + 0 * sizeof(char[sizeof(((blk *)0)->f) == sizeof(lv) ? 1 : -1]),      \
           (void *)&(lv), bk}

static int sim_slots(tg_sim *sim, slot *s)
{
    int k = 0;
    s[k++] = SLOT(sim_block, t, sim->t, 1);
    s[k++] = SLOT(sim_block, max_overlap, sim->max_overlap, 1);
    s[k++] = SLOT(sim_block, skin, sim->par.skin, 1);
    s[k++] = SLOT(sim_block, step, sim->step, 1);
    s[k++] = SLOT(sim_block, rebuilds, sim->rebuilds, 1);
    s[k++] = SLOT(sim_block, next_bid, sim->next_bid, 1);
    s[k++] = SLOT(sim_block, next_pid, sim->next_pid, 1);
    s[k++] = SLOT(sim_block, need_rebuild, sim->need_rebuild, 1);
    s[k++] = SLOT(sim_block, contacts, sim->contacts, 1);
    s[k++] = SLOT(sim_block, wall_contacts, sim->wall_contacts, 1);
    s[k++] = SLOT(sim_block, nb, sim->b.n, 1);
    s[k++] = SLOT(sim_block, ns, sim->s.n, 1);
    s[k++] = SLOT(sim_block, np, sim->p.n, 1);
    s[k++] = SLOT(sim_block, pair_ns, sim->p.ns, 1);
    s[k++] = SLOT(sim_block, nwalls, sim->nwalls, 0);  /* the case makes the walls */
    s[k++] = SLOT(sim_block, nnear, sim->s.nnear, 0);  /* made again from x0 */
    return k;
}

static int run_slots(tg_run *run, slot *s)
{
    int k = 0;
    s[k++] = SLOT(run_block, phase, run->phase, 1);
    s[k++] = SLOT(run_block, inserted, run->inserted, 1);
    s[k++] = SLOT(run_block, removed, run->removed, 1);
    s[k++] = SLOT(run_block, discharged, run->discharged, 1);
    s[k++] = SLOT(run_block, arched, run->arched, 1);
    s[k++] = SLOT(run_block, settled_count, run->settled_count, 1);
    s[k++] = SLOT(run_block, last_discharged, run->last_discharged, 1);
    s[k++] = SLOT(run_block, inserted_mass, run->inserted_mass, 1);
    s[k++] = SLOT(run_block, removed_mass, run->removed_mass, 1);
    s[k++] = SLOT(run_block, discharged_mass, run->discharged_mass, 1);
    s[k++] = SLOT(run_block, next_batch, run->next_batch, 1);
    s[k++] = SLOT(run_block, rest_since, run->rest_since, 1);
    s[k++] = SLOT(run_block, t_fill_end, run->t_fill_end, 1);
    s[k++] = SLOT(run_block, t_open, run->t_open, 1);
    s[k++] = SLOT(run_block, t_last_exit, run->t_last_exit, 1);
    s[k++] = SLOT(run_block, max_overlap_fill, run->max_overlap_fill, 1);
    s[k++] = SLOT(run_block, bed_height, run->bed_height, 1);
    s[k++] = SLOT(run_block, packing_fraction, run->packing_fraction, 1);
    s[k++] = SLOT(run_block, next_output, run->next_output, 1);
    s[k++] = SLOT(run_block, last_discharged_mass, run->last_discharged_mass, 1);
    s[k++] = SLOT(run_block, last_output_time, run->last_output_time, 1);
    s[k++] = SLOT(run_block, wall_time, run->wall_time, 1);
    s[k++] = SLOT(run_block, next_checkpoint, run->next_checkpoint, 1);
    s[k++] = SLOT(run_block, next_snapshot, run->next_snapshot, 1);
    s[k++] = SLOT(run_block, sphere_steps, run->sphere_steps, 1);
    s[k++] = SLOT(run_block, ts_offset, run->ts_offset, 1);
    s[k++] = SLOT(run_block, snapshots, run->snapshots, 1);
    s[k++] = SLOT(run_block, rng, run->rng, 1);
    return k;
}
#undef SLOT
#define MAX_SLOTS 32

static void pack_blocks(tg_run *run, sim_block *sb, run_block *rb, apart_counts *ab, int32_t *ws)
{
    tg_sim *sim = run->sim;
    memset(sb, 0, sizeof *sb);
    memset(rb, 0, sizeof *rb);
    slot s[MAX_SLOTS];
    for (int k = 0, n = sim_slots(sim, s); k < n; k++)
        memcpy((char *)sb + s[k].off, s[k].live, s[k].size);
    for (int k = 0, n = run_slots(run, s); k < n; k++)
        memcpy((char *)rb + s[k].off, s[k].live, s[k].size);
    memset(ab, 0, sizeof *ab);
    const int have_q = sim->q.start != NULL;
    ab->nq = have_q ? sim->q.n : 0;
    ab->qns = have_q ? sim->q.ns : 0;
    ab->nlate = tg_late_get(&sim->late, sim->q.n, NULL, NULL);
    rb->settle_code = !run->settle_end[0] ? 0 : (!strcmp(run->settle_end, TG_SETTLE_REST) ? 1 : 2);
    for (int w = 0; w < sim->nwalls; w++) {
        ws[2 * w] = sim->walls[w].first_seg;
        ws[2 * w + 1] = sim->walls[w].enabled;
    }
}

static void unpack_blocks(tg_run *run, const sim_block *sb, const run_block *rb,
                          const apart_counts *ab, const int32_t *ws)
{
    tg_sim *sim = run->sim;
    slot s[MAX_SLOTS];
    for (int k = 0, n = sim_slots(sim, s); k < n; k++)
        if (s[k].back)
            memcpy(s[k].live, (const char *)sb + s[k].off, s[k].size);
    for (int k = 0, n = run_slots(run, s); k < n; k++)
        if (s[k].back)
            memcpy(s[k].live, (const char *)rb + s[k].off, s[k].size);
    sim->q.n = ab->qns >= 0 ? ab->nq : 0;
    sim->q.ns = ab->qns >= 0 ? ab->qns : 0;
    for (int b = 0; b < sim->b.n; b++)
        if (sim->b.mass[b] > 0.0)
            tg_body_derive(&sim->b, b);
    run->prof_wall0 = run->wall_time; run->prof_step0 = sim->step; run->prof_ss0 = run->sphere_steps;
    run->settle_end = rb->settle_code == 0 ? "" : (rb->settle_code == 1 ? TG_SETTLE_REST : TG_SETTLE_TIMEOUT);
    for (int w = 0; w < sim->nwalls && w < sb->nwalls; w++) {
        sim->walls[w].first_seg = ws[2 * w];
        sim->walls[w].enabled = ws[2 * w + 1];
    }
}

static tg_status io_fail(tg_error *err, tg_status code, const char *fmt, const char *a, const char *b)
{
    err->code = code;
    snprintf(err->msg, sizeof err->msg, fmt, a, b);
    return code;
}

tg_status tg_checkpoint_write(tg_run *run, const char *path, tg_error *err)
{
    sim_block sb;
    run_block rb;
    apart_counts ab;
    int32_t ws[2 * 256];
    pack_blocks(run, &sb, &rb, &ab, ws);
    int32_t *late_q = malloc(((size_t)ab.nlate + 1) * sizeof *late_q);
    double *late_xi = malloc((3 * (size_t)ab.nlate + 1) * sizeof *late_xi);
    if (!late_q || !late_xi) {
        free(late_q);
        free(late_xi);
        return io_fail(err, TG_ENOMEM, "out of memory writing checkpoint %s%s", path, "");
    }
    tg_late_get(&run->sim->late, run->sim->q.n, late_q, late_xi);
    field f[MAX_FIELDS];
    int nf = fields(run, &sb, &rb, &ab, late_q, late_xi, ws, TG_CKPT_VERSION, f);
    uint64_t payload = 0;
    for (int k = 0; k < nf; k++)
        payload += 4 + 8 + strlen(f[k].name) + f[k].bytes;

    char tmp[2100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *fp = fopen(tmp, "wb");
    if (!fp) {
        free(late_q);
        free(late_xi);
        return io_fail(err, TG_EIO, "cannot write checkpoint %s: %s", tmp, strerror(errno));
    }
    uint64_t h = TG_FNV_START;
    uint32_t ver = TG_CKPT_VERSION, zero = 0;
    int bad = 0;
#define OUT(p, n)                                                                             \
    do {                                                                                      \
        if ((n) && fwrite((p), 1, (n), fp) != (n)) bad = 1;                                    \
        h = tg_fnv1a(h, (p), (n));                                                               \
    } while (0)
    OUT(magic, sizeof magic);
    OUT(&ver, 4);
    OUT(&zero, 4);
    OUT(&payload, 8);
    for (int k = 0; k < nf; k++) {
        uint32_t nl = (uint32_t)strlen(f[k].name);
        uint64_t dl = f[k].bytes;
        OUT(&nl, 4);
        OUT(&dl, 8);
        OUT(f[k].name, nl);
        if (f[k].ptr && f[k].stride) { /* gathered a chunk at a time */
            double chunk[512];
            const char *src = f[k].ptr;
            for (size_t done = 0, n = (size_t)dl / sizeof(double); done < n;) {
                size_t m = n - done < 512 ? n - done : 512;
                for (size_t e = 0; e < m; e++)
                    memcpy(&chunk[e], src + (done + e) * f[k].stride, sizeof(double));
                size_t nbytes = m * sizeof(double);
                OUT(chunk, nbytes);
                done += m;
            }
        } else if (f[k].ptr) {
            OUT(f[k].ptr, (size_t)dl);
        } else { /* nothing allocated yet (an empty bed): zeros */
            static const unsigned char zeros[64];
            for (uint64_t done = 0; done < dl; done += sizeof zeros) {
                size_t n = dl - done < sizeof zeros ? (size_t)(dl - done) : sizeof zeros;
                OUT(zeros, n);
            }
        }
    }
#undef OUT
    free(late_q);
    free(late_xi);
    if (fwrite(&h, 1, 8, fp) != 8) bad = 1;
    if (fflush(fp) != 0 || fsync(fileno(fp)) != 0) bad = 1;
    if (fclose(fp) != 0) bad = 1;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        return io_fail(err, TG_EIO, "cannot write checkpoint %s: %s", path, strerror(errno));
    }
    return TG_OK;
}

/* A field of the file: its name and where its data lie. */
typedef struct {
    char name[65];
    size_t nlen;
    long off;
    uint64_t len;
} rawfield;

static const rawfield *find(const rawfield *rf, int n, const char *name)
{
    size_t l = strlen(name);
    for (int k = 0; k < n; k++)
        if (rf[k].nlen == l && !memcmp(rf[k].name, name, l))
            return &rf[k];
    return NULL;
}

static tg_status refuse(tg_error *err, const char *path, const char *why)
{
    return io_fail(err, TG_EINPUT, "checkpoint %s refused: %s", path, why);
}

uint32_t tg_checkpoint_version(const char *path)
{
    unsigned char h[12];
    FILE *fp = fopen(path, "rb");
    int ok = fp && fread(h, 1, 12, fp) == 12 && !memcmp(h, magic, 8);
    if (fp)
        fclose(fp);
    uint32_t v = 0;
    if (ok)
        memcpy(&v, h + 8, 4);
    return v;
}

/* Reads n bytes at offset off; 0 on success. */
static int read_at(FILE *fp, long off, void *dst, size_t n)
{
    return fseek(fp, off, SEEK_SET) != 0 || (n && fread(dst, 1, n, fp) != n);
}

/* Reads a strided field (field above) at offset off; 0 on success. */
static int read_strided(FILE *fp, long off, const field *f)
{
    if (fseek(fp, off, SEEK_SET) != 0)
        return 1;
    double chunk[512];
    char *dst = f->ptr;
    for (size_t done = 0, n = f->bytes / sizeof(double); done < n;) {
        size_t m = n - done < 512 ? n - done : 512;
        if (fread(chunk, sizeof(double), m, fp) != m)
            return 1;
        for (size_t e = 0; e < m; e++)
            memcpy(dst + (done + e) * f->stride, &chunk[e], sizeof(double));
        done += m;
    }
    return 0;
}

/* An open checkpoint, its checksum checked and its field table read. */
struct tg_ckpt {
    FILE *fp;
    char path[2048];
    uint32_t ver;
    rawfield rf[MAX_FIELDS + 8];
    int nrf;
    tg_case c;
    sim_block sb;
};

/* The file is read twice from disk rather than held in memory: once for the
 * checksum, then field by field straight into the new run's arrays, so that
 * loading a state costs no more memory than the state itself. Nothing is
 * taken from a file before its checksum has been checked. */
tg_status tg_checkpoint_open(const char *path, tg_ckpt **out, tg_error *err)
{
    *out = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return io_fail(err, TG_EINPUT, "cannot open checkpoint %s: %s", path, strerror(errno));
    tg_status st = TG_OK;
    rawfield rf[MAX_FIELDS + 8];
    int nrf = 0;
    uint32_t ver;
    uint64_t payload, h_file;
    unsigned char head[24], chunk[1 << 16];
    long size = fseek(fp, 0, SEEK_END) == 0 ? ftell(fp) : -1;
    if (size <= 0) {
        st = refuse(err, path, "cannot read it (empty or unreadable file)");
        goto done;
    }
    if (size < 8 || read_at(fp, 0, head, 8) || memcmp(head, magic, 8)) {
        st = refuse(err, path, "not a tangle checkpoint (bad magic number)");
        goto done;
    }
    if (size < 32 || read_at(fp, 0, head, 24)) {
        st = refuse(err, path, "truncated (shorter than its 32-byte header and checksum)");
        goto done;
    }
    memcpy(&ver, head + 8, 4);
    if (ver < 1u || ver > TG_CKPT_VERSION) {
        char why[200];
        snprintf(why, sizeof why, "format version %u, this tangle reads versions 1 to %u", ver, TG_CKPT_VERSION);
        st = refuse(err, path, why);
        goto done;
    }
    memcpy(&payload, head + 16, 8);
    if ((uint64_t)size != 24 + payload + 8) {
        st = refuse(err, path, "truncated or padded (its length does not match its header)");
        goto done;
    }
    uint64_t h = TG_FNV_START;
    if (fseek(fp, 0, SEEK_SET) != 0) {
        st = refuse(err, path, "cannot read it (empty or unreadable file)");
        goto done;
    }
    for (long done_ = 0; done_ < size - 8;) {
        size_t n = (size_t)(size - 8 - done_) < sizeof chunk ? (size_t)(size - 8 - done_) : sizeof chunk;
        if (fread(chunk, 1, n, fp) != n) {
            st = refuse(err, path, "cannot read it (empty or unreadable file)");
            goto done;
        }
        h = tg_fnv1a(h, chunk, n);
        done_ += (long)n;
    }
    if (fread(&h_file, 1, 8, fp) != 8 || h != h_file) {
        st = refuse(err, path, "checksum mismatch: the file is corrupted");
        goto done;
    }
    for (uint64_t off = 24; off < 24 + payload;) {
        uint32_t nl;
        uint64_t dl;
        unsigned char fh[12];
        if (nrf == MAX_FIELDS + 8 || off + 12 > 24 + payload || read_at(fp, (long)off, fh, 12)) { st = refuse(err, path, "malformed field table"); goto done; }
        memcpy(&nl, fh, 4);
        memcpy(&dl, fh + 4, 8);
        off += 12;
        if (nl > 64 || off + nl + dl > 24 + payload || read_at(fp, (long)off, rf[nrf].name, nl)) { st = refuse(err, path, "malformed field table"); goto done; }
        rf[nrf].name[nl] = 0;
        rf[nrf].nlen = nl;
        rf[nrf].off = (long)(off + nl);
        rf[nrf].len = dl;
        nrf++;
        off += nl + dl;
    }
    const rawfield *fc = find(rf, nrf, "case"), *fs = find(rf, nrf, "sim");
    tg_case c;
    sim_block sb;
    if (!fc || fc->len != sizeof(tg_case) || !fs || fs->len != sizeof(sim_block) ||
        read_at(fp, fc->off, &c, sizeof c) || read_at(fp, fs->off, &sb, sizeof sb)) {
        st = refuse(err, path, "the case or simulation record is missing or of another size");
        goto done;
    }
    tg_ckpt *ck = malloc(sizeof *ck);
    if (!ck) {
        st = io_fail(err, TG_ENOMEM, "out of memory reading %s%s", path, "");
        goto done;
    }
    ck->fp = fp;
    snprintf(ck->path, sizeof ck->path, "%s", path);
    ck->ver = ver;
    memcpy(ck->rf, rf, (size_t)nrf * sizeof *rf);
    ck->nrf = nrf;
    ck->c = c;
    ck->sb = sb;
    *out = ck;
    return TG_OK;
done:
    fclose(fp);
    return st;
}

const tg_case *tg_checkpoint_case(const tg_ckpt *ck) { return &ck->c; }

void tg_checkpoint_close(tg_ckpt *ck)
{
    if (ck) {
        fclose(ck->fp);
        free(ck);
    }
}

/* A field of the bed (bodies, spheres, the list), which tg_checkpoint_load_run leaves. */
static int bed_field(const char *name)
{
    static const char *pre[] = {"body.", "sph.", "near.", "pair.", "apart", "late."};
    for (size_t k = 0; k < sizeof pre / sizeof *pre; k++)
        if (!strncmp(name, pre[k], strlen(pre[k])))
            return 1;
    return 0;
}

static tg_status load(tg_ckpt *ck, tg_run *run, int bed, tg_error *err);

tg_status tg_checkpoint_load(tg_ckpt *ck, tg_run *run, tg_error *err)
{
    return load(ck, run, 1, err);
}

tg_status tg_checkpoint_load_run(tg_ckpt *ck, tg_run *run, tg_error *err)
{
    return load(ck, run, 0, err);
}

static tg_status load(tg_ckpt *ck, tg_run *run, int bed, tg_error *err)
{
    FILE *fp = ck->fp;
    const rawfield *rf = ck->rf;
    const int nrf = ck->nrf;
    const uint32_t ver = ck->ver;
    const char *path = ck->path;
    sim_block sb = ck->sb;
    tg_status st = TG_OK;
    int32_t *late_q = NULL; /* the late contacts as read (tg_late_set) */
    double *late_xi = NULL;
    tg_sim *sim = run->sim;
    if (sb.nwalls != sim->nwalls || sb.nb < 0 || sb.ns < 0 || sb.np < 0 || sb.pair_ns < 0 ||
        (ver >= 3 && (sb.nnear < 0 || sb.nnear > sb.ns)) ||
        (bed && (tg_body_reserve(&sim->b, sb.nb + 1) || tg_spheres_reserve(&sim->s, sb.ns + 1) ||
                 tg_grid_pairs_reserve(&sim->p, sb.ns > sb.pair_ns ? sb.ns : sb.pair_ns, sb.np, 1) ||
                 tg_wall_history_reserve(&sim->s, ver >= 3 ? sb.nnear : sb.ns, 0)))) {
        st = refuse(err, path, "its sizes do not fit this case (or out of memory)");
        goto done;
    }
    /* the part apart: required from version 4, read where present before */
    apart_counts ab = {0, -1, 0, 0};
    const rawfield *fa = find(rf, nrf, "apart");
    if ((ver >= 4 && !fa) ||
        (fa && (fa->len != sizeof ab || read_at(fp, fa->off, &ab, sizeof ab) || ab.nq < 0 ||
                ab.qns < 0 || ab.qns > sb.ns || ab.nlate < 0 || ab.nlate > ab.nq ||
                (bed && tg_grid_pairs_reserve(&sim->q, ab.qns, ab.nq, 0))))) {
        st = refuse(err, path, "its part of the list apart is missing or does not fit (or out of memory)");
        goto done;
    }
    run_block rb;
    int32_t ws[2 * 256];
    field f[MAX_FIELDS];
    const size_t nlate = ab.qns >= 0 ? (size_t)ab.nlate : 0;
    late_q = malloc((nlate + 1) * sizeof *late_q);
    late_xi = malloc((3 * nlate + 1) * sizeof *late_xi);
    if (!late_q || !late_xi) {
        st = io_fail(err, TG_ENOMEM, "out of memory reading %s%s", path, "");
        goto done;
    }
    int nf = fields(run, &sb, &rb, &ab, late_q, late_xi, ws, ver, f);
    for (int k = 0; k < nf; k++) {
        if (f[k].ptr == &run->c || f[k].ptr == &sb || f[k].ptr == &ab ||
            (!bed && bed_field(f[k].name)))
            continue;
        const rawfield *r = find(rf, nrf, f[k].name);
        if (!r || r->len != f[k].bytes) {
            char why[200];
            snprintf(why, sizeof why, "field '%s' is %s", f[k].name, r ? "of the wrong size" : "missing");
            st = refuse(err, path, why);
            goto done;
        }
        if (f[k].bytes && (f[k].stride ? read_strided(fp, r->off, &f[k])
                                       : read_at(fp, r->off, f[k].ptr, f[k].bytes))) {
            st = refuse(err, path, "cannot read it (empty or unreadable file)");
            goto done;
        }
    }
    if (!bed) { /* the counts of the bed read are rank 0's: this one holds none */
        sb.nb = sb.ns = sb.np = sb.pair_ns = 0;
        ab.nq = ab.qns = 0;
    }
    unpack_blocks(run, &sb, &rb, &ab, ws);
    if (!bed) {
        sim->forces_valid = 1;
        goto done;
    }
    for (size_t k = 0; k < nlate; k++)
        if (late_q[k] < 0 || late_q[k] >= sim->q.n || (k > 0 && late_q[k] <= late_q[k - 1])) {
            st = refuse(err, path, "its late contacts are not pairs of its part of the list apart");
            goto done;
        }
    /* a checkpoint holds the bodies of one process: none is another's */
    memset(sim->b.ghost, 0, (size_t)sim->b.n);
    const tg_rigid rig = tg_sim_rigid(sim);
    if (tg_late_set(&sim->late, sim->q.n, (int)nlate, late_q, late_xi) ||
        tg_body_map_spheres(&rig)) {
        st = io_fail(err, TG_ENOMEM, "out of memory reading %s%s", path, "");
        goto done;
    }
    /* the wall slots read become the old ones, indexed by near[] (before
     * version 3, one set per sphere), and the near list is made again from
     * x0 as the last rebuild made it, taking them over */
    if (ver < 3)
        for (int s = 0; s < sim->s.n; s++)
            sim->s.near[s] = s;
    tg_wall_history_retire(&sim->s);
    if (tg_wall_mark_near(&sim->s, sim->walls, sim->nwalls, sim->par.skin)) {
        st = io_fail(err, TG_ENOMEM, "out of memory reading %s%s", path, "");
        goto done;
    }
    /* the slots as read (every sphere's, before version 3) are not needed
     * again: the next rebuild makes the old set the size of the near list */
    free(sim->s.okey);
    free(sim->s.oxi);
    sim->s.okey = NULL;
    sim->s.oxi = NULL;
    sim->s.old_cap = 0;
    if (tg_contact_prepare(sim)) {
        st = io_fail(err, TG_ENOMEM, "out of memory reading %s%s", path, "");
        goto done;
    }
    sim->forces_valid = 1;
done:
    free(late_q);
    free(late_xi);
    return st;
}
