/* snapshot.c: VTK snapshots that ParaView opens without plugins (SPEC §2).
 *
 *  OUTDIR/vessel.vtp                   the vessel profile revolved into a
 *                                      surface (64 segments around), cell
 *                                      array part = profile segment
 *                                      (0: the shutter, 1: the cone,
 *                                      2: the cylinder), so the shutter can
 *                                      be hidden with a Threshold on part;
 *  OUTDIR/snapshots/snap_NNNNN.vtp     one point per element sphere with
 *                                      radius, cluster_id, shape_id,
 *                                      velocity and layer; NNNNN counts
 *                                      from 0;
 *  OUTDIR/snapshots.pvd                the collection over time, rewritten
 *                                      whole (temporary name, rename) after
 *                                      every snapshot.
 *
 * The files are VTK XML PolyData with inline binary arrays: format="binary",
 * each array base64 encoded as one block of a UInt64 byte count followed by
 * the values, in the machine's byte order (the byte_order attribute says
 * which), as VTK's own writer does for uncompressed data. Spheres are
 * written cluster by cluster in insertion order. FieldData carries
 * TimeValue (simulated time, s), which ParaView shows as the time of a
 * lone file, and time_open_s (-1 before the outlet opened).
 *
 * viz/snapread.c reads them back.
 */
#include "snapshot.h"
#include "core/error.h"
#include "output.h"
#include "bed/bed.h"
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define TG_VESSEL_SEGMENTS 64

int tg_snapshot_little_endian(void)
{
    uint16_t one = 1;
    unsigned char c;
    memcpy(&c, &one, 1);
    return c == 1;
}

/* ---- a text buffer that grows ------------------------------------------- */

typedef struct {
    char *s;
    size_t n, cap;
    int bad;
} tbuf;

static void tb_reserve(tbuf *b, size_t extra)
{
    if (b->bad || b->n + extra + 1 <= b->cap)
        return;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + extra + 1)
        cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) {
        b->bad = 1;
        return;
    }
    b->s = s;
    b->cap = cap;
}

static void tb_printf(tbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void tb_printf(tbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (w < 0) {
        b->bad = 1;
        return;
    }
    tb_reserve(b, (size_t)w);
    if (b->bad)
        return;
    va_start(ap, fmt);
    vsnprintf(b->s + b->n, (size_t)w + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)w;
}

/* ---- base64 --------------------------------------------------------------- */

static const char b64chars[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

typedef struct {
    tbuf *b;
    unsigned char carry[3];
    int nc;
} b64enc;

static void b64_group(tbuf *b, const unsigned char *g, int n)
{
    char *o = b->s + b->n;
    o[0] = b64chars[g[0] >> 2];
    o[1] = b64chars[((g[0] & 3) << 4) | (n > 1 ? g[1] >> 4 : 0)];
    o[2] = n > 1 ? b64chars[((g[1] & 15) << 2) | (n > 2 ? g[2] >> 6 : 0)] : '=';
    o[3] = n > 2 ? b64chars[g[2] & 63] : '=';
    b->n += 4;
}

static void b64_feed(b64enc *e, const void *data, size_t len)
{
    const unsigned char *p = data;
    tb_reserve(e->b, 4 * (len / 3 + 2));
    if (e->b->bad)
        return;
    while (len > 0) {
        e->carry[e->nc++] = *p++;
        len--;
        if (e->nc == 3) {
            b64_group(e->b, e->carry, 3);
            e->nc = 0;
        }
    }
}

static void b64_finish(b64enc *e)
{
    tb_reserve(e->b, 4);
    if (e->b->bad)
        return;
    if (e->nc > 0) {
        for (int k = e->nc; k < 3; k++)
            e->carry[k] = 0;
        b64_group(e->b, e->carry, e->nc);
    }
    e->nc = 0;
    e->b->s[e->b->n] = '\0';
}

/* A DataArray: header and values encoded as one base64 block. ntuples >= 0
 * adds NumberOfTuples (FieldData needs it). */
static void put_array(tbuf *b, const char *type, const char *name, int ncomp, long ntuples,
                      const void *data, size_t bytes)
{
    tb_printf(b, "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\"", type, name, ncomp);
    if (ntuples >= 0)
        tb_printf(b, " NumberOfTuples=\"%ld\"", ntuples);
    tb_printf(b, " format=\"binary\">\n");
    uint64_t h = (uint64_t)bytes;
    b64enc e = {b, {0}, 0};
    b64_feed(&e, &h, sizeof h);
    b64_feed(&e, data, bytes);
    b64_finish(&e);
    tb_printf(b, "\n</DataArray>\n");
}

static void put_header(tbuf *b)
{
    tb_printf(b,
              "<?xml version=\"1.0\"?>\n"
              "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"%s\" "
              "header_type=\"UInt64\">\n<PolyData>\n",
              tg_snapshot_little_endian() ? "LittleEndian" : "BigEndian");
}

static int make_dir(const char *dir)
{
    return mkdir(dir, 0777) == 0 || errno == EEXIST ? 0 : -1;
}

/* ---- the collection -------------------------------------------------------- */

/* Value of attribute name in the tag text [p, end): copies it to out. */
int tg_snapshot_tag_attr(const char *p, const char *end, const char *name, char *out, size_t len)
{
    size_t nl = strlen(name);
    for (const char *q = p; q + nl + 2 < end; q++) {
        if ((q == p || isspace((unsigned char)q[-1])) && !strncmp(q, name, nl) && q[nl] == '=' &&
            q[nl + 1] == '"') {
            const char *v = q + nl + 2, *ve = v;
            while (ve < end && *ve != '"')
                ve++;
            if (ve >= end)
                return -1;
            size_t n = (size_t)(ve - v) < len - 1 ? (size_t)(ve - v) : len - 1;
            memcpy(out, v, n);
            out[n] = '\0';
            return 0;
        }
    }
    return -1;
}

char *tg_snapshot_read_file(const char *path, size_t *len, tg_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        tg_error_set(err, TG_EIO, "cannot read %s: %s", path, strerror(errno));
        return NULL;
    }
    tbuf b = {0};
    char chunk[65536];
    size_t got;
    while ((got = fread(chunk, 1, sizeof chunk, f)) > 0) {
        tb_reserve(&b, got);
        if (b.bad)
            break;
        memcpy(b.s + b.n, chunk, got);
        b.n += got;
    }
    int bad = ferror(f);
    fclose(f);
    if (b.bad || bad || !b.s) {
        free(b.s);
        tg_error_set(err, b.bad ? TG_ENOMEM : TG_EIO, "cannot read %s%s", path,
             b.bad ? ": out of memory" : (bad ? "" : ": empty file"));
        return NULL;
    }
    b.s[b.n] = '\0';
    *len = b.n;
    return b.s;
}

int tg_snapshot_pvd_entries(const char *text, tg_pvd_line **out)
{
    int n = 0, cap = 0;
    tg_pvd_line *v = NULL;
    for (const char *p = strstr(text, "<DataSet"); p; p = strstr(p + 1, "<DataSet")) {
        const char *e = strstr(p, "/>");
        if (!e)
            break;
        char file[256];
        int idx;
        if (tg_snapshot_tag_attr(p, e, "file", file, sizeof file) ||
            sscanf(file, "snapshots/snap_%d.vtp", &idx) != 1)
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            tg_pvd_line *nv = realloc(v, (size_t)cap * sizeof *v);
            if (!nv)
                break;
            v = nv;
        }
        size_t len = (size_t)(e + 2 - p) < sizeof v[n].line - 1 ? (size_t)(e + 2 - p)
                                                                : sizeof v[n].line - 1;
        memcpy(v[n].line, p, len);
        v[n].line[len] = '\0';
        v[n].index = idx;
        n++;
    }
    *out = v;
    return n;
}

/* Rewrites OUTDIR/snapshots.pvd: the entries of snapshots before index
 * (read from the old file; after a resume that drops any snapshot written
 * after the checkpoint) and the new one, if index >= 0. */
static tg_status write_pvd(const tg_run *run, int index, double time, tg_error *err)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/snapshots.pvd", run->outdir);
    tg_pvd_line *old = NULL;
    int nold = 0;
    if (index > 0) {
        size_t len;
        tg_error ignore;
        char *text = tg_snapshot_read_file(path, &len, &ignore);
        if (text) {
            nold = tg_snapshot_pvd_entries(text, &old);
            free(text);
        }
    }
    tbuf b = {0};
    tb_printf(&b, "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"%s\">\n"
                  "<Collection>\n",
              tg_snapshot_little_endian() ? "LittleEndian" : "BigEndian");
    for (int k = 0; k < nold; k++)
        if (old[k].index < index)
            tb_printf(&b, "%s\n", old[k].line);
    if (index >= 0)
        tb_printf(&b,
                  "<DataSet timestep=\"%.10g\" group=\"\" part=\"0\" "
                  "file=\"snapshots/snap_%05d.vtp\"/>\n",
                  time, index);
    tb_printf(&b, "</Collection>\n</VTKFile>\n");
    free(old);
    tg_status st = b.bad ? tg_error_set(err, TG_ENOMEM, "out of memory") : tg_write_atomic(path, b.s, b.n, err);
    free(b.s);
    return st;
}

/* ---- writers ----------------------------------------------------------------- */

tg_status tg_snapshot_walls(tg_run *run, tg_error *err)
{
    if (!run->outdir[0])
        return TG_OK;
    const tg_wall *w = &run->sim->walls[run->vessel];
    const int M = TG_VESSEL_SEGMENTS, np = w->npts;
    int nseg = np - 1;
    size_t npoints = (size_t)np * M, ncells = (size_t)nseg * M;
    double *pts = malloc(3 * npoints * sizeof *pts);
    int64_t *conn = malloc(4 * ncells * sizeof *conn), *offs = malloc(ncells * sizeof *offs);
    int32_t *part = malloc(ncells * sizeof *part);
    if (!pts || !conn || !offs || !part) {
        free(pts); free(conn); free(offs); free(part);
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    }
    for (int k = 0; k < np; k++)
        for (int j = 0; j < M; j++) {
            double phi = 2.0 * M_PI * j / M;
            double *p = pts + 3 * ((size_t)k * M + j);
            p[0] = w->r[k] * cos(phi);
            p[1] = w->r[k] * sin(phi);
            p[2] = w->z[k];
        }
    size_t nc = 0, c = 0;
    for (int k = 0; k < nseg; k++)
        for (int j = 0; j < M; j++) {
            int64_t a = (int64_t)k * M + j, b = (int64_t)k * M + (j + 1) % M;
            int64_t d = (int64_t)(k + 1) * M + j, e = (int64_t)(k + 1) * M + (j + 1) % M;
            /* a point on the axis is one point: a triangle there */
            if (w->r[k] == 0.0) {
                conn[nc++] = a; conn[nc++] = e; conn[nc++] = d;
            } else if (w->r[k + 1] == 0.0) {
                conn[nc++] = a; conn[nc++] = b; conn[nc++] = d;
            } else {
                conn[nc++] = a; conn[nc++] = b; conn[nc++] = e; conn[nc++] = d;
            }
            offs[c] = (int64_t)nc;
            part[c] = k;
            c++;
        }
    tbuf b = {0};
    put_header(&b);
    /* run.c: segment 0 of the vessel profile is the shutter */
    int32_t shutter = 1;
    tb_printf(&b, "<FieldData>\n");
    put_array(&b, "Float64", "profile_r", 1, np, w->r, (size_t)np * sizeof(double));
    put_array(&b, "Float64", "profile_z", 1, np, w->z, (size_t)np * sizeof(double));
    put_array(&b, "Int32", "shutter_segments", 1, 1, &shutter, sizeof shutter);
    tb_printf(&b, "</FieldData>\n");
    tb_printf(&b,
              "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
              "NumberOfStrips=\"0\" NumberOfPolys=\"%zu\">\n",
              npoints, ncells);
    tb_printf(&b, "<Points>\n");
    put_array(&b, "Float64", "Points", 3, -1, pts, 3 * npoints * sizeof *pts);
    tb_printf(&b, "</Points>\n<CellData Scalars=\"part\">\n");
    put_array(&b, "Int32", "part", 1, -1, part, ncells * sizeof *part);
    tb_printf(&b, "</CellData>\n<Polys>\n");
    put_array(&b, "Int64", "connectivity", 1, -1, conn, nc * sizeof *conn);
    put_array(&b, "Int64", "offsets", 1, -1, offs, ncells * sizeof *offs);
    tb_printf(&b, "</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    free(pts); free(conn); free(offs); free(part);

    tg_status st;
    char path[2048];
    snprintf(path, sizeof path, "%s/vessel.vtp", run->outdir);
    if (b.bad)
        st = tg_error_set(err, TG_ENOMEM, "out of memory");
    else
        st = tg_write_atomic(path, b.s, b.n, err);
    free(b.s);
    if (st == TG_OK && run->c.snapshot_interval > 0.0) {
        snprintf(path, sizeof path, "%s/snapshots", run->outdir);
        if (make_dir(path))
            return tg_error_set(err, TG_EIO, "cannot create %s: %s", path, strerror(errno));
        st = write_pvd(run, -1, 0.0, err); /* a new run: an empty collection */
    }
    return st;
}

tg_status tg_snapshot_write(tg_run *run, tg_error *err)
{
    if (!run->outdir[0])
        return TG_OK;
    const tg_sim *sim = run->sim;
    const tg_bodies *B = &sim->b;
    const tg_spheres *S = &sim->s;
    size_t n = 0;
    for (int b = 0; b < B->n; b++)
        if (B->mass[b] > 0.0)
            n += (size_t)sim->shapes[B->shape[b]]->n;
    size_t m = n ? n : 1;
    double *pos = malloc(3 * m * sizeof *pos), *vel = malloc(3 * m * sizeof *vel);
    double *rad = malloc(m * sizeof *rad);
    int64_t *cid = malloc(m * sizeof *cid), *conn = malloc(m * sizeof *conn);
    int64_t *offs = malloc(m * sizeof *offs);
    int32_t *shp = malloc(m * sizeof *shp), *lay = malloc(m * sizeof *lay);
    int32_t *ent = malloc(m * sizeof *ent);
    tg_status st = TG_OK;
    tbuf b = {0};
    if (!pos || !vel || !rad || !cid || !conn || !offs || !shp || !lay || !ent) {
        st = tg_error_set(err, TG_ENOMEM, "out of memory");
        goto done;
    }
    /* the present bodies in index order are the measured clusters */
    if ((st = tg_bed_entangle(run, NULL, err)) != TG_OK)
        goto done;
    size_t i = 0;
    int mc = 0;
    for (int bi = 0; bi < B->n; bi++) {
        if (B->mass[bi] <= 0.0)
            continue; /* removed, gone at the next rebuild */
        const tg_cluster_rec *cr = &run->cl[B->id[bi]];
        int count = run->ent_count[mc++];
        int ns = sim->shapes[B->shape[bi]]->n;
        for (int k = 0; k < ns; k++, i++) {
            int s = B->sph_of[B->first[bi] + k];
            pos[3 * i] = S->kin[s].x; pos[3 * i + 1] = S->kin[s].y; pos[3 * i + 2] = S->kin[s].z;
            vel[3 * i] = S->kin[s].vx; vel[3 * i + 1] = S->kin[s].vy; vel[3 * i + 2] = S->kin[s].vz;
            rad[i] = S->rad[s];
            cid[i] = B->id[bi];
            shp[i] = cr->shape;
            lay[i] = cr->layer;
            ent[i] = count;
            conn[i] = (int64_t)i;
            offs[i] = (int64_t)i + 1;
        }
    }
    double t = sim->t, topen = run->t_open >= 0.0 ? run->t_open : -1.0;
    put_header(&b);
    tb_printf(&b, "<FieldData>\n");
    put_array(&b, "Float64", "TimeValue", 1, 1, &t, sizeof t);
    put_array(&b, "Float64", "time_open_s", 1, 1, &topen, sizeof topen);
    tb_printf(&b, "</FieldData>\n");
    tb_printf(&b,
              "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"0\" "
              "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
              n, n);
    tb_printf(&b, "<Points>\n");
    put_array(&b, "Float64", "Points", 3, -1, pos, 3 * n * sizeof *pos);
    tb_printf(&b, "</Points>\n<PointData Scalars=\"layer\" Vectors=\"velocity\">\n");
    put_array(&b, "Float64", "radius", 1, -1, rad, n * sizeof *rad);
    put_array(&b, "Int64", "cluster_id", 1, -1, cid, n * sizeof *cid);
    put_array(&b, "Int32", "shape_id", 1, -1, shp, n * sizeof *shp);
    put_array(&b, "Float64", "velocity", 3, -1, vel, 3 * n * sizeof *vel);
    put_array(&b, "Int32", "layer", 1, -1, lay, n * sizeof *lay);
    put_array(&b, "Int32", "entangled", 1, -1, ent, n * sizeof *ent);
    tb_printf(&b, "</PointData>\n<Verts>\n");
    put_array(&b, "Int64", "connectivity", 1, -1, conn, n * sizeof *conn);
    put_array(&b, "Int64", "offsets", 1, -1, offs, n * sizeof *offs);
    tb_printf(&b, "</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    if (b.bad) {
        st = tg_error_set(err, TG_ENOMEM, "out of memory");
        goto done;
    }
    char path[2048];
    snprintf(path, sizeof path, "%s/snapshots", run->outdir);
    if (make_dir(path)) {
        st = tg_error_set(err, TG_EIO, "cannot create %s: %s", path, strerror(errno));
        goto done;
    }
    int index = run->snapshots;
    snprintf(path, sizeof path, "%s/snapshots/snap_%05d.vtp", run->outdir, index);
    if ((st = tg_write_atomic(path, b.s, b.n, err)) != TG_OK)
        goto done;
    if ((st = write_pvd(run, index, t, err)) != TG_OK)
        goto done;
    run->snapshots++;
done:
    free(b.s);
    free(pos); free(vel); free(rad); free(cid); free(conn); free(offs); free(shp); free(lay);
    free(ent);
    return st;
}

/* ---- reading back ------------------------------------------------------------ */
