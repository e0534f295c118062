/* snapread.c: reads back the snapshots that io/snapshot.c writes (tangle
 * render), accepting the subset of VTK XML that they use, in base64 or
 * ascii. */
#include "viz.h"
#include "core/error.h"
#include "io/snapshot.h"
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    char section[32]; /* Points, PointData, CellData, FieldData, Verts, ... */
    char name[64];
    int ncomp;
    size_t nv;        /* values */
    double *v;
} varray;

typedef struct {
    varray *a;
    int n;
    long npoints;     /* of the (first) Piece, -1 if none */
} vfile;

static void vfile_free(vfile *f)
{
    for (int k = 0; k < f->n; k++)
        free(f->a[k].v);
    free(f->a);
    f->a = NULL;
    f->n = 0;
}

static const varray *vfind(const vfile *f, const char *section, const char *name)
{
    for (int k = 0; k < f->n; k++)
        if (!strcmp(f->a[k].section, section) && !strcmp(f->a[k].name, name))
            return &f->a[k];
    return NULL;
}

static int b64_value(int c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

/* Decodes base64 text [p, end), skipping whitespace; returns bytes or -1. */
static long b64_decode(const char *p, const char *end, unsigned char *out)
{
    long n = 0;
    unsigned acc = 0;
    int bits = 0;
    for (; p < end; p++) {
        if (isspace((unsigned char)*p))
            continue;
        if (*p == '=') {
            bits = 0; /* padding: the group ends; a new one may follow */
            acc = 0;
            continue;
        }
        int v = b64_value((unsigned char)*p);
        if (v < 0)
            return -1;
        acc = (acc << 6) | (unsigned)v;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out[n++] = (unsigned char)((acc >> bits) & 0xff);
        }
    }
    return n;
}

typedef struct {
    const char *name;
    int size;
    char kind; /* f float, i signed, u unsigned */
} vtype;

static const vtype vtypes[] = {
    {"Float32", 4, 'f'}, {"Float64", 8, 'f'}, {"Int8", 1, 'i'},  {"Int16", 2, 'i'},
    {"Int32", 4, 'i'},   {"Int64", 8, 'i'},   {"UInt8", 1, 'u'}, {"UInt16", 2, 'u'},
    {"UInt32", 4, 'u'},  {"UInt64", 8, 'u'},
};

static double convert(const unsigned char *p, const vtype *t, int swap)
{
    unsigned char b[8];
    for (int k = 0; k < t->size; k++)
        b[k] = swap ? p[t->size - 1 - k] : p[k];
    switch (t->kind) {
    case 'f':
        if (t->size == 4) { float f; memcpy(&f, b, 4); return f; }
        else { double d; memcpy(&d, b, 8); return d; }
    case 'i':
        if (t->size == 1) { int8_t v; memcpy(&v, b, 1); return v; }
        if (t->size == 2) { int16_t v; memcpy(&v, b, 2); return v; }
        if (t->size == 4) { int32_t v; memcpy(&v, b, 4); return v; }
        { int64_t v; memcpy(&v, b, 8); return (double)v; }
    default:
        if (t->size == 1) { uint8_t v; memcpy(&v, b, 1); return v; }
        if (t->size == 2) { uint16_t v; memcpy(&v, b, 2); return v; }
        if (t->size == 4) { uint32_t v; memcpy(&v, b, 4); return v; }
        { uint64_t v; memcpy(&v, b, 8); return (double)v; }
    }
}

/* Parses the text of a .vtp into its arrays. */
static tg_status vtp_parse(const char *path, char *text, size_t len, vfile *out, tg_error *err)
{
    memset(out, 0, sizeof *out);
    out->npoints = -1;
    const char *end = text + len, *p = text;
    char section[32] = "";
    int hsize = 4, swap = 0, cap = 0, seen_vtk = 0;
    unsigned char *buf = NULL;
    tg_status st = TG_OK;
    while (st == TG_OK && (p = memchr(p, '<', (size_t)(end - p))) != NULL) {
        if (!strncmp(p, "<?", 2) || !strncmp(p, "<!--", 4)) {
            const char *q = strstr(p, p[1] == '?' ? "?>" : "-->");
            if (!q) { st = tg_error_set(err, TG_EIO, "%s: unterminated markup", path); break; }
            p = q + 2;
            continue;
        }
        const char *te = memchr(p, '>', (size_t)(end - p));
        if (!te) { st = tg_error_set(err, TG_EIO, "%s: unterminated tag", path); break; }
        char tag[32];
        int closing = p[1] == '/';
        size_t k = 0;
        for (const char *q = p + 1 + closing; q < te && k < sizeof tag - 1 &&
                                              (isalnum((unsigned char)*q) || *q == '_'); q++)
            tag[k++] = *q;
        tag[k] = '\0';
        int selfclose = te[-1] == '/';
        static const char *sections[] = {"Points", "PointData", "CellData", "FieldData",
                                         "Verts",  "Lines",     "Strips",   "Polys"};
        int is_section = 0;
        for (size_t s = 0; s < sizeof sections / sizeof *sections; s++)
            if (!strcmp(tag, sections[s])) is_section = 1;
        if (closing) {
            if (is_section) section[0] = '\0';
            p = te + 1;
            continue;
        }
        char val[64];
        if (!strcmp(tag, "VTKFile")) {
            seen_vtk = 1;
            if (tg_snapshot_tag_attr(p, te, "type", val, sizeof val) || strcmp(val, "PolyData")) {
                st = tg_error_set(err, TG_EIO, "%s: not a VTK PolyData file", path);
                break;
            }
            if (!tg_snapshot_tag_attr(p, te, "header_type", val, sizeof val))
                hsize = !strcmp(val, "UInt64") ? 8 : 4;
            if (!tg_snapshot_tag_attr(p, te, "byte_order", val, sizeof val))
                swap = (!strcmp(val, "BigEndian")) == tg_snapshot_little_endian();
            if (!tg_snapshot_tag_attr(p, te, "compressor", val, sizeof val) && val[0]) {
                st = tg_error_set(err, TG_EIO, "%s: compressed data (%s) not supported", path, val);
                break;
            }
        } else if (!strcmp(tag, "Piece")) {
            if (out->npoints < 0 && !tg_snapshot_tag_attr(p, te, "NumberOfPoints", val, sizeof val))
                out->npoints = atol(val);
        } else if (!strcmp(tag, "AppendedData")) {
            st = tg_error_set(err, TG_EIO, "%s: appended data not supported", path);
            break;
        } else if (is_section && !selfclose) {
            snprintf(section, sizeof section, "%s", tag);
        } else if (!strcmp(tag, "DataArray")) {
            char type[32] = "", format[32] = "ascii", nm[64] = "";
            tg_snapshot_tag_attr(p, te, "type", type, sizeof type);
            tg_snapshot_tag_attr(p, te, "format", format, sizeof format);
            tg_snapshot_tag_attr(p, te, "Name", nm, sizeof nm);
            int ncomp = 1;
            if (!tg_snapshot_tag_attr(p, te, "NumberOfComponents", val, sizeof val))
                ncomp = atoi(val);
            const vtype *vt = NULL;
            for (size_t t = 0; t < sizeof vtypes / sizeof *vtypes; t++)
                if (!strcmp(type, vtypes[t].name)) vt = &vtypes[t];
            if (!vt || ncomp < 1) {
                st = tg_error_set(err, TG_EIO, "%s: DataArray %s: type '%s' not supported", path, nm, type);
                break;
            }
            const char *cs = te + 1, *ce = selfclose ? cs : strstr(cs, "</DataArray>");
            if (!ce) { st = tg_error_set(err, TG_EIO, "%s: DataArray %s not closed", path, nm); break; }
            varray a;
            memset(&a, 0, sizeof a);
            snprintf(a.section, sizeof a.section, "%s", section);
            snprintf(a.name, sizeof a.name, "%s", nm);
            a.ncomp = ncomp;
            if (!strcmp(format, "binary")) {
                size_t chars = (size_t)(ce - cs);
                unsigned char *nb = realloc(buf, chars * 3 / 4 + 8);
                if (!nb) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
                buf = nb;
                long nbytes = b64_decode(cs, ce, buf);
                if (nbytes < hsize) {
                    st = tg_error_set(err, TG_EIO, "%s: DataArray %s: bad base64", path, nm);
                    break;
                }
                uint64_t h = 0;
                if (hsize == 8) {
                    vtype ut = {"UInt64", 8, 'u'};
                    h = (uint64_t)convert(buf, &ut, swap);
                } else {
                    vtype ut = {"UInt32", 4, 'u'};
                    h = (uint64_t)convert(buf, &ut, swap);
                }
                if (h > (uint64_t)(nbytes - hsize) || h % (uint64_t)vt->size) {
                    st = tg_error_set(err, TG_EIO, "%s: DataArray %s: header says %llu bytes, %ld present",
                              path, nm, (unsigned long long)h, nbytes - hsize);
                    break;
                }
                a.nv = (size_t)(h / (uint64_t)vt->size);
                a.v = malloc((a.nv ? a.nv : 1) * sizeof *a.v);
                if (!a.v) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
                for (size_t q = 0; q < a.nv; q++)
                    a.v[q] = convert(buf + hsize + q * (size_t)vt->size, vt, swap);
            } else if (!strcmp(format, "ascii")) {
                size_t vcap = 64;
                a.v = malloc(vcap * sizeof *a.v);
                char *q = (char *)cs;
                while (a.v) {
                    char *qe;
                    double d = strtod(q, &qe);
                    if (qe == q || qe > ce)
                        break;
                    if (a.nv == vcap) {
                        vcap *= 2;
                        double *nv = realloc(a.v, vcap * sizeof *a.v);
                        if (!nv) { free(a.v); a.v = NULL; break; }
                        a.v = nv;
                    }
                    a.v[a.nv++] = d;
                    q = qe;
                }
                if (!a.v) { st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
            } else {
                st = tg_error_set(err, TG_EIO, "%s: DataArray %s: format '%s' not supported", path, nm, format);
                break;
            }
            if (out->n == cap) {
                cap = cap ? 2 * cap : 16;
                varray *na = realloc(out->a, (size_t)cap * sizeof *na);
                if (!na) { free(a.v); st = tg_error_set(err, TG_ENOMEM, "out of memory"); break; }
                out->a = na;
            }
            out->a[out->n++] = a;
            p = selfclose ? te + 1 : ce + strlen("</DataArray>");
            continue;
        }
        p = te + 1;
    }
    free(buf);
    if (st == TG_OK && !seen_vtk)
        st = tg_error_set(err, TG_EIO, "%s: not a VTK XML file", path);
    if (st != TG_OK)
        vfile_free(out);
    return st;
}

static tg_status vtp_load(const char *path, vfile *out, tg_error *err)
{
    size_t len;
    char *text = tg_snapshot_read_file(path, &len, err);
    if (!text)
        return err->code;
    tg_status st = vtp_parse(path, text, len, out, err);
    free(text);
    return st;
}

void tg_snap_free(tg_snap *s)
{
    if (!s)
        return;
    free(s->pos); free(s->vel); free(s->radius); free(s->cluster); free(s->shape); free(s->layer);
    free(s->entangled);
    memset(s, 0, sizeof *s);
}

tg_status tg_snap_read(const char *path, tg_snap *out, tg_error *err)
{
    memset(out, 0, sizeof *out);
    vfile f;
    tg_status st = vtp_load(path, &f, err);
    if (st != TG_OK)
        return st;
    long n = f.npoints;
    const varray *P = vfind(&f, "Points", "Points"), *r = vfind(&f, "PointData", "radius");
    const varray *c = vfind(&f, "PointData", "cluster_id"), *s = vfind(&f, "PointData", "shape_id");
    const varray *v = vfind(&f, "PointData", "velocity"), *l = vfind(&f, "PointData", "layer");
    const varray *t = vfind(&f, "FieldData", "TimeValue"), *o = vfind(&f, "FieldData", "time_open_s");
    const varray *e = vfind(&f, "PointData", "entangled"); /* not in older snapshots */
    if (!P)
        for (int k = 0; k < f.n && !P; k++)
            if (!strcmp(f.a[k].section, "Points")) P = &f.a[k];
    struct { const varray *a; const char *name; int nc; } need[] = {
        {P, "Points", 3}, {r, "radius", 1}, {c, "cluster_id", 1}, {s, "shape_id", 1},
        {v, "velocity", 3}, {l, "layer", 1}};
    if (n < 0)
        st = tg_error_set(err, TG_EIO, "%s: no Piece with NumberOfPoints", path);
    for (size_t k = 0; st == TG_OK && k < sizeof need / sizeof *need; k++) {
        if (!need[k].a)
            st = tg_error_set(err, TG_EIO, "%s: no point array %s (not a tangle snapshot?)", path, need[k].name);
        else if (need[k].a->ncomp != need[k].nc || need[k].a->nv != (size_t)n * (size_t)need[k].nc)
            st = tg_error_set(err, TG_EIO, "%s: array %s has %zu values, want %ld x %d", path, need[k].name,
                      need[k].a->nv, n, need[k].nc);
    }
    if (st == TG_OK) {
        size_t m = n > 0 ? (size_t)n : 1;
        out->n = (int)n;
        out->time = t && t->nv ? t->v[0] : 0.0;
        out->time_open = o && o->nv ? o->v[0] : -1.0;
        out->pos = malloc(3 * m * sizeof *out->pos);
        out->vel = malloc(3 * m * sizeof *out->vel);
        out->radius = malloc(m * sizeof *out->radius);
        out->cluster = malloc(m * sizeof *out->cluster);
        out->shape = malloc(m * sizeof *out->shape);
        out->layer = malloc(m * sizeof *out->layer);
        int has_ent = e && e->ncomp == 1 && e->nv == (size_t)n;
        out->entangled = has_ent ? malloc(m * sizeof *out->entangled) : NULL;
        if (!out->pos || !out->vel || !out->radius || !out->cluster || !out->shape || !out->layer ||
            (has_ent && !out->entangled)) {
            tg_snap_free(out);
            st = tg_error_set(err, TG_ENOMEM, "out of memory");
        } else {
            memcpy(out->pos, P->v, 3 * (size_t)n * sizeof(double));
            memcpy(out->vel, v->v, 3 * (size_t)n * sizeof(double));
            memcpy(out->radius, r->v, (size_t)n * sizeof(double));
            for (long i = 0; i < n; i++) {
                out->cluster[i] = (int64_t)c->v[i];
                out->shape[i] = (int32_t)s->v[i];
                out->layer[i] = (int32_t)l->v[i];
                if (has_ent)
                    out->entangled[i] = (int32_t)e->v[i];
            }
        }
    }
    vfile_free(&f);
    return st;
}

static int cmp_entry(const void *a, const void *b)
{
    const tg_snap_entry *x = a, *y = b;
    if (x->time != y->time)
        return (x->time > y->time) - (x->time < y->time);
    return (x->index > y->index) - (x->index < y->index);
}

tg_status tg_snap_list(const char *rundir, tg_snap_entry **list, int *n, tg_error *err)
{
    *list = NULL;
    *n = 0;
    char path[2048];
    snprintf(path, sizeof path, "%s/snapshots.pvd", rundir);
    size_t len;
    char *text = tg_snapshot_read_file(path, &len, err);
    if (!text)
        return tg_error_set(err, TG_EIO, "%s: cannot read %s (was the run made with run.snapshot_interval > 0?)",
                    rundir, path);
    tg_pvd_line *lines = NULL;
    int nl = tg_snapshot_pvd_entries(text, &lines);
    free(text);
    tg_snap_entry *e = malloc((size_t)(nl > 0 ? nl : 1) * sizeof *e);
    if (!e) {
        free(lines);
        return tg_error_set(err, TG_ENOMEM, "out of memory");
    }
    int m = 0;
    for (int k = 0; k < nl; k++) {
        const char *p = lines[k].line, *pe = p + strlen(p);
        char ts[64];
        if (tg_snapshot_tag_attr(p, pe, "timestep", ts, sizeof ts) ||
            tg_snapshot_tag_attr(p, pe, "file", e[m].file, sizeof e[m].file))
            continue;
        e[m].time = strtod(ts, NULL);
        e[m].index = lines[k].index;
        m++;
    }
    free(lines);
    if (m == 0) {
        free(e);
        return tg_error_set(err, TG_EINPUT, "%s lists no snapshots", path);
    }
    qsort(e, (size_t)m, sizeof *e, cmp_entry);
    *list = e;
    *n = m;
    return TG_OK;
}

tg_status tg_vessel_read(const char *rundir, tg_profile *out, tg_error *err)
{
    memset(out, 0, sizeof *out);
    char path[2048];
    snprintf(path, sizeof path, "%s/vessel.vtp", rundir);
    vfile f;
    tg_status st = vtp_load(path, &f, err);
    if (st != TG_OK)
        return st;
    const varray *r = vfind(&f, "FieldData", "profile_r"), *z = vfind(&f, "FieldData", "profile_z");
    const varray *sh = vfind(&f, "FieldData", "shutter_segments");
    int cap = (int)(sizeof out->r / sizeof out->r[0]);
    if (!r || !z || r->nv != z->nv || r->nv < 2 || r->nv > (size_t)cap) {
        st = tg_error_set(err, TG_EIO, "%s: no vessel profile (FieldData profile_r, profile_z)", path);
    } else {
        out->npts = (int)r->nv;
        memcpy(out->r, r->v, r->nv * sizeof(double));
        memcpy(out->z, z->v, z->nv * sizeof(double));
        out->shutter_segs = sh && sh->nv ? (int)sh->v[0] : 0;
    }
    vfile_free(&f);
    return st;
}
