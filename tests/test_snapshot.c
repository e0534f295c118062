/* VTK snapshots (src/io/snapshot.c) read back by a strict reader of their own.
 *
 * A tiny run of the default case (20 clusters of a 50/50 u(2:6,90) /
 * z(3:4,45) mix in a 0.4 m vessel, snapshots every 0.05 s) is stopped at
 * t = 0.07 s, its clusters are given made-up settled layers (id mod 5, so
 * that the layer array carries something other than -1) and a snapshot is
 * written by hand. The files are then parsed by the XML reader below, which
 * is independent of the library's: every element must be closed by its own
 * name, attributes must be quoted and not repeated, only DataArray may hold
 * text, base64 must be well formed (length a multiple of 4, padding only at
 * the end), and each array's block must start with a header (UInt64 or
 * UInt32 as VTKFile's header_type says) equal to the byte count that
 * follows it.
 *
 * (1) snap_00002.vtp: VTKFile type="PolyData"; Piece NumberOfPoints = the
 *     spheres of the live clusters, NumberOfVerts the same; Points (Float64,
 *     3 components), PointData radius (Float64, 1), cluster_id (Int64, 1),
 *     shape_id (Int32, 1), velocity (Float64, 3), layer (Int32, 1); Verts
 *     connectivity 0..n-1 and offsets 1..n; FieldData TimeValue and
 *     time_open_s. Values against the simulation's state at that moment,
 *     cluster by cluster in insertion order, spheres in shape order: doubles
 *     bitwise, integers exactly.
 * (2) The library's own reader (tg_snap_read, used by tangle render) gives
 *     the same values, bitwise.
 * (3) snapshots.pvd: VTKFile type="Collection" listing snap_00000 ..
 *     snap_00002, each existing, with timestep equal to the file's TimeValue
 *     (relative 1e-9: the .pvd prints 10 significant digits) and the run
 *     loop's two at t = 0 and 0.05 s (within dt/2).
 * (4) A resumed run that writes snapshot 1 again (as after a checkpoint taken
 *     between snapshots 0 and 1) leaves the .pvd listing 0 and 1 only.
 * (5) vessel.vtp: 64 segments around x 4 profile points; 192 cells, 64 per
 *     profile segment, cell array part 0, 1, 2 (0: the shutter), triangles
 *     at the axis, quads elsewhere; every point at its profile point's
 *     radius and height (1e-12 m); FieldData profile_r, profile_z bitwise
 *     equal to the vessel wall's.
 */
#include "check.h"
#include "io/snapshot.h"
#include "viz.h"
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- a strict little XML reader ---------------------------------------------- */

typedef struct xnode {
    char name[32];
    int nattr;
    char an[24][40];
    char av[24][256];
    struct xnode **kid;
    int nkid;
    const char *text; /* character data (DataArray only) */
    size_t textlen;
} xnode;

static char xerr[512];

static void xfree(xnode *n)
{
    if (!n) return;
    for (int k = 0; k < n->nkid; k++) xfree(n->kid[k]);
    free(n->kid);
    free(n);
}

static int name_char(int c) { return isalnum(c) || c == '_' || c == '-' || c == ':'; }

static xnode *xparse_element(const char **pp)
{
    const char *p = *pp;
    if (*p != '<' || !isalpha((unsigned char)p[1])) {
        snprintf(xerr, sizeof xerr, "expected an element at '%.20s'", p);
        return NULL;
    }
    xnode *n = calloc(1, sizeof *n);
    p++;
    size_t k = 0;
    while (name_char((unsigned char)*p) && k < sizeof n->name - 1) n->name[k++] = *p++;
    for (;;) {
        int ws = 0;
        while (isspace((unsigned char)*p)) { p++; ws = 1; }
        if (*p == '/' && p[1] == '>') { *pp = p + 2; return n; }
        if (*p == '>') { p++; break; }
        if (!ws || !isalpha((unsigned char)*p) || n->nattr == 24) {
            snprintf(xerr, sizeof xerr, "<%s>: bad attribute at '%.20s'", n->name, p);
            xfree(n);
            return NULL;
        }
        char *an = n->an[n->nattr], *av = n->av[n->nattr];
        k = 0;
        while (name_char((unsigned char)*p) && k < 39) an[k++] = *p++;
        an[k] = '\0';
        if (p[0] != '=' || p[1] != '"') {
            snprintf(xerr, sizeof xerr, "<%s>: attribute %s not name=\"value\"", n->name, an);
            xfree(n);
            return NULL;
        }
        p += 2;
        k = 0;
        while (*p && *p != '"' && *p != '<' && k < 255) av[k++] = *p++;
        av[k] = '\0';
        if (*p != '"') {
            snprintf(xerr, sizeof xerr, "<%s>: attribute %s not closed", n->name, an);
            xfree(n);
            return NULL;
        }
        p++;
        for (int a = 0; a < n->nattr; a++)
            if (!strcmp(n->an[a], an)) {
                snprintf(xerr, sizeof xerr, "<%s>: attribute %s twice", n->name, an);
                xfree(n);
                return NULL;
            }
        n->nattr++;
    }
    for (;;) {
        const char *t = p;
        while (*p && *p != '<') p++;
        int blank = 1;
        for (const char *q = t; q < p; q++) if (!isspace((unsigned char)*q)) blank = 0;
        if (!blank) {
            if (strcmp(n->name, "DataArray") || n->text) {
                snprintf(xerr, sizeof xerr, "<%s>: unexpected text '%.20s'", n->name, t);
                xfree(n);
                return NULL;
            }
            n->text = t;
            n->textlen = (size_t)(p - t);
        }
        if (!*p) {
            snprintf(xerr, sizeof xerr, "<%s> not closed", n->name);
            xfree(n);
            return NULL;
        }
        if (p[1] == '/') {
            size_t l = strlen(n->name);
            if (strncmp(p + 2, n->name, l) || p[2 + l] != '>') {
                snprintf(xerr, sizeof xerr, "<%s> closed by '%.20s'", n->name, p);
                xfree(n);
                return NULL;
            }
            *pp = p + 3 + l;
            return n;
        }
        xnode *c = xparse_element(&p);
        if (!c) { xfree(n); return NULL; }
        n->kid = realloc(n->kid, (size_t)(n->nkid + 1) * sizeof *n->kid);
        n->kid[n->nkid++] = c;
    }
}

static xnode *xparse(const char *text)
{
    const char *p = text;
    const char *decl = "<?xml version=\"1.0\"?>";
    if (strncmp(p, decl, strlen(decl))) {
        snprintf(xerr, sizeof xerr, "no XML declaration");
        return NULL;
    }
    p += strlen(decl);
    while (isspace((unsigned char)*p)) p++;
    xnode *root = xparse_element(&p);
    if (!root) return NULL;
    while (isspace((unsigned char)*p)) p++;
    if (*p) {
        snprintf(xerr, sizeof xerr, "text after the root element");
        xfree(root);
        return NULL;
    }
    return root;
}

static const char *xattr(const xnode *n, const char *name)
{
    for (int a = 0; n && a < n->nattr; a++)
        if (!strcmp(n->an[a], name)) return n->av[a];
    return NULL;
}

static int xcount(const xnode *n, const char *name)
{
    int c = 0;
    for (int k = 0; n && k < n->nkid; k++) c += !strcmp(n->kid[k]->name, name);
    return c;
}

/* The only child called name (NULL if none or several). */
static const xnode *xchild(const xnode *n, const char *name)
{
    const xnode *f = NULL;
    for (int k = 0; n && k < n->nkid; k++)
        if (!strcmp(n->kid[k]->name, name)) {
            if (f) return NULL;
            f = n->kid[k];
        }
    return f;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)len + 1);
    if (fread(s, 1, (size_t)len, f) != (size_t)len) { free(s); s = NULL; }
    else s[len] = '\0';
    fclose(f);
    return s;
}

/* Strict base64: returns the byte count, or -1. */
static long b64_strict(const char *t, size_t len, unsigned char **out)
{
    char *c = malloc(len + 1);
    size_t n = 0;
    for (size_t i = 0; i < len; i++)
        if (!isspace((unsigned char)t[i])) c[n++] = t[i];
    if (n % 4) { free(c); return -1; }
    static const char *al = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    unsigned char *o = malloc(n / 4 * 3 + 1);
    long m = 0;
    for (size_t i = 0; i < n; i += 4) {
        int v[4], pad = 0;
        for (int k = 0; k < 4; k++) {
            if (c[i + k] == '=') {
                if (i + 4 != n || k < 2) { free(c); free(o); return -1; }
                v[k] = 0;
                pad++;
            } else {
                if (pad) { free(c); free(o); return -1; }
                const char *q = strchr(al, c[i + k]);
                if (!q || !c[i + k]) { free(c); free(o); return -1; }
                v[k] = (int)(q - al);
            }
        }
        unsigned w = (unsigned)(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
        o[m++] = (unsigned char)(w >> 16);
        if (pad < 2) o[m++] = (unsigned char)(w >> 8);
        if (pad < 1) o[m++] = (unsigned char)w;
    }
    free(c);
    *out = o;
    return m;
}

static int little_endian(void)
{
    uint16_t x = 1;
    unsigned char b;
    memcpy(&b, &x, 1);
    return b == 1;
}

/* A decoded DataArray. */
typedef struct {
    int ok;
    unsigned char *bytes;
    size_t nbytes;
} blob;

static int type_size(const char *type)
{
    if (!strcmp(type, "Float64") || !strcmp(type, "Int64") || !strcmp(type, "UInt64")) return 8;
    if (!strcmp(type, "Float32") || !strcmp(type, "Int32") || !strcmp(type, "UInt32")) return 4;
    return 0;
}

/* Finds the DataArray Name=name under parent and checks its attributes and
 * binary block; ntuples >= 0 requires NumberOfTuples. */
static blob get_array(const xnode *root, const xnode *parent, const char *name, const char *type,
                      int ncomp, long ntuples, const char *what)
{
    blob b = {0, NULL, 0};
    char msg[256];
    const xnode *a = NULL;
    int found = 0;
    for (int k = 0; parent && k < parent->nkid; k++) {
        const xnode *c = parent->kid[k];
        if (strcmp(c->name, "DataArray")) continue;
        const char *nm = xattr(c, "Name");
        if (nm && !strcmp(nm, name)) { a = c; found++; }
    }
    snprintf(msg, sizeof msg, "%s: exactly one DataArray Name=\"%s\"", what, name);
    CHECK(msg, found == 1);
    if (found != 1) return b;
    const char *t = xattr(a, "type"), *f = xattr(a, "format"), *nc = xattr(a, "NumberOfComponents");
    snprintf(msg, sizeof msg, "%s %s: type=\"%s\" (got %s)", what, name, type, t ? t : "none");
    CHECK(msg, t && !strcmp(t, type));
    snprintf(msg, sizeof msg, "%s %s: format=\"binary\"", what, name);
    CHECK(msg, f && !strcmp(f, "binary"));
    snprintf(msg, sizeof msg, "%s %s: NumberOfComponents=\"%d\" (got %s)", what, name, ncomp,
             nc ? nc : "none (means 1)");
    CHECK(msg, (nc ? atoi(nc) : 1) == ncomp);
    if (ntuples >= 0) {
        const char *nt = xattr(a, "NumberOfTuples");
        snprintf(msg, sizeof msg, "%s %s: NumberOfTuples=\"%ld\"", what, name, ntuples);
        CHECK(msg, nt && atol(nt) == ntuples);
    }
    const char *ht = xattr(root, "header_type");
    int hs = ht && !strcmp(ht, "UInt64") ? 8 : (!ht || !strcmp(ht, "UInt32") ? 4 : 0);
    unsigned char *raw = NULL;
    long n = a->text ? b64_strict(a->text, a->textlen, &raw) : -1;
    snprintf(msg, sizeof msg, "%s %s: well-formed base64 with a %d-byte header", what, name, hs);
    CHECK(msg, hs > 0 && n >= hs);
    if (!(hs > 0 && n >= hs)) { free(raw); return b; }
    uint64_t h = 0;
    unsigned char hb[8];
    for (int k = 0; k < hs; k++) hb[k] = little_endian() ? raw[k] : raw[hs - 1 - k];
    if (hs == 8) memcpy(&h, hb, 8);
    else { uint32_t h32; memcpy(&h32, hb, 4); h = h32; }
    snprintf(msg, sizeof msg, "%s %s: header %llu = bytes after it %ld", what, name,
             (unsigned long long)h, n - hs);
    CHECK(msg, h == (uint64_t)(n - hs));
    int ts = type_size(type);
    snprintf(msg, sizeof msg, "%s %s: %ld bytes = tuples x components x %d", what, name, n - hs, ts);
    CHECK(msg, ts > 0 && (n - hs) % (ts * ncomp) == 0);
    b.ok = h == (uint64_t)(n - hs);
    b.bytes = raw;
    b.nbytes = (size_t)(n - hs);
    memmove(raw, raw + hs, b.nbytes);
    return b;
}

static const xnode *piece_of(const xnode *root, const char *file)
{
    char msg[256];
    snprintf(msg, sizeof msg, "%s: VTKFile type=\"PolyData\", byte_order of this machine", file);
    const char *bo = xattr(root, "byte_order");
    CHECK(msg, root && !strcmp(root->name, "VTKFile") && xattr(root, "type") &&
                   !strcmp(xattr(root, "type"), "PolyData") && bo &&
                   !strcmp(bo, little_endian() ? "LittleEndian" : "BigEndian"));
    const xnode *pd = xchild(root, "PolyData");
    snprintf(msg, sizeof msg, "%s: one PolyData with one Piece", file);
    CHECK(msg, pd && xcount(pd, "Piece") == 1);
    return pd ? xchild(pd, "Piece") : NULL;
}

/* ---- the run --------------------------------------------------------------------- */

static void rm_tree(const char *dir)
{
    char cmd[2200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) printf("note: could not remove %s\n", dir);
}

int main(void)
{
    char outdir[1024];
    const char *bd = getenv("TG_BINARY_DIR");
    snprintf(outdir, sizeof outdir, "%s/test_snapshot.out", bd ? bd : ".");
    rm_tree(outdir);
    char *ov[] = {"particles.count=20", "particles.shapes=u(2:6,90) 0.5, z(3:4,45) 0.5",
                  "vessel.diameter=0.4", "vessel.height=0.6", "vessel.outlet_diameter=0.2",
                  "run.end_time=0.1", "run.snapshot_interval=0.05", "run.seed=7"};
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(NULL, (int)(sizeof ov / sizeof *ov), ov, &c, &err) != TG_OK) {
        printf("FAIL case: %s\n", err.msg);
        return 1;
    }
    tg_run *run;
    if (tg_run_create(&c, outdir, &run, &err) != TG_OK) {
        printf("FAIL run: %s\n", err.msg);
        return 1;
    }
    tg_status st = tg_run_execute(run, 0.07, &err);
    CHECK("run to t = 0.07 s", st == TG_OK);
    if (st != TG_OK) printf("  %s\n", err.msg);
    CHECK("run loop wrote 2 snapshots (t = 0, 0.05)", run->snapshots == 2);
    tg_sim *sim = run->sim;
    for (int i = 0; i < run->inserted; i++) run->cl[i].layer = i % 5;
    st = tg_snapshot_write(run, &err);
    CHECK("snapshot by hand", st == TG_OK && run->snapshots == 3);

    /* the state it was written from */
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    int n = 0, shapes_seen[2] = {0, 0};
    for (int b = 0; b < B->n; b++)
        if (B->mass[b] > 0.0) n += sim->shapes[B->shape[b]]->n;
    double *xp = malloc(3 * (size_t)n * sizeof *xp), *xv = malloc(3 * (size_t)n * sizeof *xv);
    double *xr = malloc((size_t)n * sizeof *xr);
    int64_t *xc = malloc((size_t)n * sizeof *xc);
    int32_t *xs = malloc((size_t)n * sizeof *xs), *xl = malloc((size_t)n * sizeof *xl);
    int i = 0;
    for (int b = 0; b < B->n; b++) {
        if (B->mass[b] <= 0.0) continue;
        for (int k = 0; k < sim->shapes[B->shape[b]]->n; k++, i++) {
            int s = B->sph_of[B->first[b] + k];
            xp[3 * i] = S->kin[s].x; xp[3 * i + 1] = S->kin[s].y; xp[3 * i + 2] = S->kin[s].z;
            xv[3 * i] = S->kin[s].vx; xv[3 * i + 1] = S->kin[s].vy; xv[3 * i + 2] = S->kin[s].vz;
            xr[i] = S->rad[s];
            xc[i] = B->id[b];
            xs[i] = run->cl[B->id[b]].shape;
            xl[i] = run->cl[B->id[b]].layer;
            shapes_seen[xs[i] & 1] = 1;
        }
    }
    printf("state: t = %.6f s, %d clusters, %d spheres\n", sim->t, B->n, n);
    /* each sphere's entangled value: its cluster's count, by every pair
     * of the written positions tested (entangle.h) */
    int32_t *xe = malloc((size_t)n * sizeof *xe);
    {
        int nc = 0, *first = malloc((size_t)B->n * sizeof *first), *sof = malloc((size_t)B->n * sizeof *sof);
        int *cnt = malloc((size_t)B->n * sizeof *cnt);
        for (int b = 0, at = 0; b < B->n; b++) {
            if (B->mass[b] <= 0.0) continue;
            first[nc] = at;
            sof[nc++] = run->cl[B->id[b]].shape;
            at += sim->shapes[B->shape[b]]->n;
        }
        tg_ent_bed bed = {nc, sof, first, xp};
        tg_ent_count_all_pairs(run->ent_shape, &bed, cnt);
        for (int c2 = 0, at = 0; c2 < nc; c2++)
            for (int k = 0; k < run->ent_shape[sof[c2]].n; k++)
                xe[at++] = cnt[c2];
        free(first); free(sof); free(cnt);
    }
    CHECK("some clusters of each shape present", n > 0 && shapes_seen[0] && shapes_seen[1]);

    /* (1) the hand-written snapshot, strictly */
    char path[2048];
    snprintf(path, sizeof path, "%s/snapshots/snap_00002.vtp", outdir);
    char *text = slurp(path);
    CHECK("snap_00002.vtp exists", text != NULL);
    xnode *root = text ? xparse(text) : NULL;
    if (text && !root) printf("  parse error: %s\n", xerr);
    CHECK("snap_00002.vtp is well-formed XML", root != NULL);
    const xnode *piece = piece_of(root, "snap_00002.vtp");
    const char *np = xattr(piece, "NumberOfPoints"), *nv = xattr(piece, "NumberOfVerts");
    CHECK_ABS("NumberOfPoints = spheres of live clusters", np ? atof(np) : -1, n, 0);
    CHECK_ABS("NumberOfVerts = NumberOfPoints", nv ? atof(nv) : -1, n, 0);
    const xnode *pts = xchild(piece, "Points"), *pdat = xchild(piece, "PointData");
    const xnode *verts = xchild(piece, "Verts");
    const xnode *fd = xchild(xchild(root, "PolyData"), "FieldData");
    CHECK("Points, PointData, Verts, FieldData present once", pts && pdat && verts && fd);
    CHECK("Points holds one DataArray", pts && pts->nkid == 1);
    blob bp = get_array(root, pts, "Points", "Float64", 3, -1, "Points");
    blob br = get_array(root, pdat, "radius", "Float64", 1, -1, "PointData");
    blob bc = get_array(root, pdat, "cluster_id", "Int64", 1, -1, "PointData");
    blob bs = get_array(root, pdat, "shape_id", "Int32", 1, -1, "PointData");
    blob bv = get_array(root, pdat, "velocity", "Float64", 3, -1, "PointData");
    blob bl = get_array(root, pdat, "layer", "Int32", 1, -1, "PointData");
    blob be = get_array(root, pdat, "entangled", "Int32", 1, -1, "PointData");
    blob bcon = get_array(root, verts, "connectivity", "Int64", 1, -1, "Verts");
    blob boff = get_array(root, verts, "offsets", "Int64", 1, -1, "Verts");
    blob bt = get_array(root, fd, "TimeValue", "Float64", 1, 1, "FieldData");
    blob bo = get_array(root, fd, "time_open_s", "Float64", 1, 1, "FieldData");
    CHECK("PointData holds exactly those 6 arrays", pdat && pdat->nkid == 6);
    size_t N = (size_t)n;
    CHECK_ABS("Points length (values)", bp.nbytes / 8.0, 3.0 * n, 0);
    CHECK_ABS("radius length", br.nbytes / 8.0, n, 0);
    CHECK_ABS("cluster_id length", bc.nbytes / 8.0, n, 0);
    CHECK_ABS("shape_id length", bs.nbytes / 4.0, n, 0);
    CHECK_ABS("velocity length (values)", bv.nbytes / 8.0, 3.0 * n, 0);
    CHECK_ABS("layer length", bl.nbytes / 4.0, n, 0);
    CHECK_ABS("connectivity length", bcon.nbytes / 8.0, n, 0);
    CHECK_ABS("offsets length", boff.nbytes / 8.0, n, 0);
    CHECK("positions bitwise", bp.nbytes == 24 * N && !memcmp(bp.bytes, xp, 24 * N));
    CHECK("radii bitwise", br.nbytes == 8 * N && !memcmp(br.bytes, xr, 8 * N));
    CHECK("velocities bitwise", bv.nbytes == 24 * N && !memcmp(bv.bytes, xv, 24 * N));
    CHECK("cluster ids exact", bc.nbytes == 8 * N && !memcmp(bc.bytes, xc, 8 * N));
    CHECK("shape ids exact", bs.nbytes == 4 * N && !memcmp(bs.bytes, xs, 4 * N));
    CHECK("layers exact (id mod 5)", bl.nbytes == 4 * N && !memcmp(bl.bytes, xl, 4 * N));
    CHECK("entangled: each sphere its cluster's count, as every pair tested gives it",
          be.nbytes == 4 * N && !memcmp(be.bytes, xe, 4 * N));
    int verts_ok = bcon.nbytes == 8 * N && boff.nbytes == 8 * N;
    for (size_t k = 0; verts_ok && k < N; k++) {
        int64_t cc, oo;
        memcpy(&cc, bcon.bytes + 8 * k, 8);
        memcpy(&oo, boff.bytes + 8 * k, 8);
        verts_ok = cc == (int64_t)k && oo == (int64_t)k + 1;
    }
    CHECK("Verts: one vertex per point, connectivity 0..n-1, offsets 1..n", verts_ok);
    double tv = NAN, to = NAN;
    if (bt.nbytes == 8) memcpy(&tv, bt.bytes, 8);
    if (bo.nbytes == 8) memcpy(&to, bo.bytes, 8);
    CHECK("TimeValue = simulated time, bitwise", bt.nbytes == 8 && !memcmp(bt.bytes, &sim->t, 8));
    CHECK_ABS("time_open_s before opening", to, -1.0, 0.0);

    /* (2) the library's reader */
    tg_snap sn;
    st = tg_snap_read(path, &sn, &err);
    CHECK("tg_snap_read", st == TG_OK);
    if (st == TG_OK) {
        int same = sn.n == n && !memcmp(sn.pos, xp, 24 * N) && !memcmp(sn.vel, xv, 24 * N) &&
                   !memcmp(sn.radius, xr, 8 * N) && !memcmp(sn.cluster, xc, 8 * N) &&
                   !memcmp(sn.shape, xs, 4 * N) && !memcmp(sn.layer, xl, 4 * N) &&
                   sn.entangled && !memcmp(sn.entangled, xe, 4 * N) &&
                   !memcmp(&sn.time, &sim->t, 8) && sn.time_open == -1.0;
        CHECK("tg_snap_read gives the same values bitwise", same);
        tg_snap_free(&sn);
    }
    blob all[] = {bp, br, bc, bs, bv, bl, be, bcon, boff, bt, bo};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++) free(all[k].bytes);
    xfree(root);
    free(text);

    /* (3) the collection */
    snprintf(path, sizeof path, "%s/snapshots.pvd", outdir);
    text = slurp(path);
    root = text ? xparse(text) : NULL;
    if (text && !root) printf("  parse error: %s\n", xerr);
    CHECK("snapshots.pvd is well-formed XML", root != NULL);
    CHECK("pvd: VTKFile type=\"Collection\"",
          root && xattr(root, "type") && !strcmp(xattr(root, "type"), "Collection"));
    const xnode *col = xchild(root, "Collection");
    CHECK_ABS("pvd: DataSet entries", col ? xcount(col, "DataSet") : -1, 3, 0);
    double want_t[3] = {0.0, 0.05, sim->t};
    for (int k = 0; col && k < col->nkid && k < 3; k++) {
        const xnode *d = col->kid[k];
        char want[64], msg[256];
        snprintf(want, sizeof want, "snapshots/snap_%05d.vtp", k);
        const char *file = xattr(d, "file"), *ts = xattr(d, "timestep");
        snprintf(msg, sizeof msg, "pvd entry %d: file=\"%s\" (got %s)", k, want, file ? file : "none");
        CHECK(msg, file && !strcmp(file, want));
        snprintf(path, sizeof path, "%s/%s", outdir, want);
        st = tg_snap_read(path, &sn, &err);
        snprintf(msg, sizeof msg, "pvd entry %d: the file reads", k);
        CHECK(msg, st == TG_OK);
        if (st != TG_OK) { printf("  %s\n", err.msg); continue; }
        snprintf(msg, sizeof msg, "pvd entry %d: timestep = the file's TimeValue", k);
        CHECK_REL(msg, ts ? atof(ts) : NAN, sn.time, 1e-9);
        snprintf(msg, sizeof msg, "pvd entry %d: time (tol dt/2)", k);
        CHECK_ABS(msg, sn.time, want_t[k], 0.5 * c.dt);
        snprintf(msg, sizeof msg, "pvd entry %d: spheres > 0", k);
        CHECK(msg, sn.n > 0);
        tg_snap_free(&sn);
    }
    xfree(root);
    free(text);

    /* (4) snapshot 1 written again, as by a run resumed from before it */
    run->snapshots = 1;
    st = tg_snapshot_write(run, &err);
    snprintf(path, sizeof path, "%s/snapshots.pvd", outdir);
    text = slurp(path);
    root = text ? xparse(text) : NULL;
    col = xchild(root, "Collection");
    CHECK_ABS("after rewriting snapshot 1: pvd entries", col ? xcount(col, "DataSet") : -1, 2, 0);
    CHECK("  ... snap_00000 then snap_00001",
          col && col->nkid == 2 && !strcmp(xattr(col->kid[0], "file"), "snapshots/snap_00000.vtp") &&
              !strcmp(xattr(col->kid[1], "file"), "snapshots/snap_00001.vtp"));
    xfree(root);
    free(text);

    /* (5) the vessel */
    const tg_wall *w = &sim->walls[run->vessel];
    snprintf(path, sizeof path, "%s/vessel.vtp", outdir);
    text = slurp(path);
    root = text ? xparse(text) : NULL;
    if (text && !root) printf("  parse error: %s\n", xerr);
    CHECK("vessel.vtp is well-formed XML", root != NULL);
    piece = piece_of(root, "vessel.vtp");
    const int M = 64;
    int npt = w->npts * M, ncell = (w->npts - 1) * M;
    const char *vnp = xattr(piece, "NumberOfPoints"), *vnc = xattr(piece, "NumberOfPolys");
    CHECK_ABS("vessel NumberOfPoints", vnp ? atof(vnp) : -1, npt, 0);
    CHECK_ABS("vessel NumberOfPolys", vnc ? atof(vnc) : -1, ncell, 0);
    pts = xchild(piece, "Points");
    const xnode *cd = xchild(piece, "CellData"), *polys = xchild(piece, "Polys");
    fd = xchild(xchild(root, "PolyData"), "FieldData");
    blob vp = get_array(root, pts, "Points", "Float64", 3, -1, "vessel Points");
    blob vpart = get_array(root, cd, "part", "Int32", 1, -1, "vessel CellData");
    blob vcon = get_array(root, polys, "connectivity", "Int64", 1, -1, "vessel Polys");
    blob voff = get_array(root, polys, "offsets", "Int64", 1, -1, "vessel Polys");
    blob vr = get_array(root, fd, "profile_r", "Float64", 1, w->npts, "vessel FieldData");
    blob vz = get_array(root, fd, "profile_z", "Float64", 1, w->npts, "vessel FieldData");
    CHECK("profile_r bitwise", vr.nbytes == 8 * (size_t)w->npts && !memcmp(vr.bytes, w->r, vr.nbytes));
    CHECK("profile_z bitwise", vz.nbytes == 8 * (size_t)w->npts && !memcmp(vz.bytes, w->z, vz.nbytes));
    double worst = 0.0;
    if (vp.nbytes == 24 * (size_t)npt)
        for (int k = 0; k < npt; k++) {
            double p[3];
            memcpy(p, vp.bytes + 24 * (size_t)k, 24);
            int prof = k / M;
            worst = fmax(worst, fabs(hypot(p[0], p[1]) - w->r[prof]));
            worst = fmax(worst, fabs(p[2] - w->z[prof]));
        }
    CHECK_ABS("vessel points on the revolved profile (m)", worst, 0.0, 1e-12);
    int counts[3] = {0, 0, 0}, cells_ok = vpart.nbytes == 4 * (size_t)ncell &&
                                          voff.nbytes == 8 * (size_t)ncell && vcon.bytes;
    int64_t prev = 0;
    for (int k = 0; cells_ok && k < ncell; k++) {
        int32_t pt;
        int64_t off;
        memcpy(&pt, vpart.bytes + 4 * (size_t)k, 4);
        memcpy(&off, voff.bytes + 8 * (size_t)k, 8);
        if (pt < 0 || pt > 2) { cells_ok = 0; break; }
        counts[pt]++;
        int size = (int)(off - prev);
        int want = (w->r[pt] == 0.0 || w->r[pt + 1] == 0.0) ? 3 : 4;
        if (size != want) cells_ok = 0;
        if (off < prev || (size_t)off > vcon.nbytes / 8) { cells_ok = 0; break; }
        for (int64_t q = prev; cells_ok && q < off; q++) {
            int64_t id;
            memcpy(&id, vcon.bytes + 8 * (size_t)q, 8);
            /* a cell of segment pt joins profile points pt and pt + 1 */
            if (id < 0 || id >= npt || (id / M != pt && id / M != pt + 1)) cells_ok = 0;
        }
        prev = off;
    }
    CHECK("vessel cells: triangles at the axis, quads elsewhere, on their segment", cells_ok);
    CHECK_ABS("vessel connectivity length", vcon.nbytes / 8.0, (double)prev, 0);
    CHECK("vessel: 64 cells per part 0 (shutter), 1, 2",
          counts[0] == M && counts[1] == M && counts[2] == M);
    blob vall[] = {vp, vpart, vcon, voff, vr, vz};
    for (size_t k = 0; k < sizeof vall / sizeof *vall; k++) free(vall[k].bytes);
    xfree(root);
    free(text);

    tg_profile prof;
    st = tg_vessel_read(outdir, &prof, &err);
    CHECK("tg_vessel_read: the profile and one shutter segment",
          st == TG_OK && prof.npts == w->npts && !memcmp(prof.r, w->r, 8 * (size_t)w->npts) &&
              !memcmp(prof.z, w->z, 8 * (size_t)w->npts) && prof.shutter_segs == 1);

    free(xp); free(xv); free(xr); free(xc); free(xs); free(xl); free(xe);
    tg_run_free(run);
    rm_tree(outdir);
    return check_done();
}
