/* config.c: case files (INI, read with libinih) and their validation.
 *
 * One table lists every key: its section, type, field, allowed range and
 * default. Defaults, parsing, range checks, the "did you mean" suggestion and
 * docs/case-files.md all come from it. Cross-key checks (outlet narrower than
 * the bed, dt against the Rayleigh time, shapes that parse and fit, a
 * removal depth below the largest cluster's reach) run after the
 * whole file is read, and still name the line of the key at fault. A key
 * given twice, a case without [particles] count and a line too long for
 * inih are refused too (docs/case-files.md). Nothing is written anywhere:
 * a bad case stops before any work.
 */
#include "tangle.h"
#include "core/hash.h"
#include "core/error.h"
#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef enum { K_DOUBLE, K_INT, K_LONG, K_STRING, K_ENUM, K_SHAPES } ktype;

typedef struct keydef {
    const char *section, *key;
    ktype type;
    size_t off;
    double lo, hi;      /* allowed range */
    int lo_open, hi_open;
    const char *def;    /* default, as it would be written in the file */
    const char *doc;
} keydef;

#define F(field) offsetof(tg_case, field)
#define INF 1e300

/* clang-format off */
static const keydef keys[] = {
    {"run", "name", K_STRING, F(name), 0, 0, 0, 0, "tangle", "name of the run, used in plots"},
    {"run", "seed", K_LONG, F(seed), 0, 4294967295.0, 0, 0, "1", "random seed of insertion"},
    {"run", "end_time", K_DOUBLE, F(end_time), 0, INF, 1, 0, "90", "s, from the start of filling"},
    {"run", "threads", K_INT, F(threads), 0, 1024, 0, 0, "0", "OpenMP threads, 0: all cores"},
    {"run", "output_interval", K_DOUBLE, F(output_interval), 0, INF, 1, 0, "0.05", "s between time-series rows"},
    {"run", "snapshot_interval", K_DOUBLE, F(snapshot_interval), 0, INF, 0, 0, "0", "s between VTK snapshots, 0: none"},
    {"run", "checkpoint_interval", K_DOUBLE, F(checkpoint_interval), 0, INF, 0, 0, "0", "s of simulated time between checkpoints, 0: none"},
    {"run", "progress_interval", K_DOUBLE, F(progress_interval), 0, INF, 1, 0, "10", "s of wall time between progress lines when not on a terminal"},
    {"time", "dt", K_DOUBLE, F(dt), 0, INF, 1, 0, "5e-5", "time step, s"},
    {"time", "skin", K_DOUBLE, F(skin_factor), 0, 10, 1, 0, "0.2", "Verlet skin as a fraction of the element radius"},
    {"time", "max_dt_rayleigh", K_DOUBLE, F(max_dt_rayleigh), 0, 1, 1, 0, "0.3", "largest dt as a fraction of the Rayleigh time"},
    {"material", "youngs_modulus", K_DOUBLE, F(particle.E), 0, INF, 1, 0, "1e7", "Pa"},
    {"material", "poisson_ratio", K_DOUBLE, F(particle.nu), -1, 0.5, 1, 1, "0.35", ""},
    {"material", "restitution", K_DOUBLE, F(particle.e), 0, 1, 1, 0, "0.97", "coefficient of restitution"},
    {"material", "friction", K_DOUBLE, F(particle.mu), 0, INF, 0, 0, "0.3", "Coulomb friction coefficient"},
    {"material", "density", K_DOUBLE, F(particle.density), 0, INF, 1, 0, "1760", "kg/m^3"},
    {"wall", "youngs_modulus", K_DOUBLE, F(wall.E), 0, INF, 1, 0, "1e7", "Pa"},
    {"wall", "poisson_ratio", K_DOUBLE, F(wall.nu), -1, 0.5, 1, 1, "0.35", ""},
    {"wall", "restitution", K_DOUBLE, F(wall.e), 0, 1, 1, 0, "0.97", ""},
    {"wall", "friction", K_DOUBLE, F(wall.mu), 0, INF, 0, 0, "0.3", ""},
    {"vessel", "diameter", K_DOUBLE, F(bed_diameter), 0, INF, 1, 0, "1.8", "m, of the cylinder"},
    {"vessel", "height", K_DOUBLE, F(bed_height), 0, INF, 1, 0, "4", "m, of the cylinder above the cone"},
    {"vessel", "cone_angle", K_DOUBLE, F(cone_angle_deg), 0, 90, 0, 1, "30", "degrees, cone wall from the horizontal"},
    {"vessel", "outlet_diameter", K_DOUBLE, F(outlet_diameter), 0, INF, 1, 0, "0.8", "m"},
    {"vessel", "remove_depth", K_DOUBLE, F(remove_depth), 0, INF, 1, 0, "0.5", "m below the outlet where clusters are removed"},
    {"particles", "shapes", K_SHAPES, 0, 0, 0, 0, 0, "u(2:6,90)", "SHAPE [fraction], SHAPE [fraction] ..."},
    {"particles", "radius", K_DOUBLE, F(radius), 0, INF, 1, 0, "0.015", "element sphere radius, m"},
    {"particles", "count", K_INT, F(count), 1, 1e8, 0, 0, "27000", "clusters to insert"},
    {"fill", "mode", K_ENUM, F(fill_follow), 0, 1, 0, 0, "follow", "top | follow"},
    {"fill", "drop_height", K_DOUBLE, F(drop_height), 0, INF, 0, 0, "0.2", "m, follow: gap between the bed top and the region"},
    {"fill", "region_height", K_DOUBLE, F(region_height), 0, INF, 1, 0, "0.4", "m"},
    {"fill", "batch", K_INT, F(batch), 0, 1e8, 0, 0, "0", "clusters per batch, 0: as many as fit"},
    {"fill", "interval", K_DOUBLE, F(fill_interval), 0, INF, 1, 0, "0.4", "s between batches"},
    {"fill", "insert_speed", K_DOUBLE, F(insert_speed), 0, INF, 0, 0, "0", "m/s downward at insertion"},
    {"fill", "max_attempts", K_INT, F(max_attempts), 1, 1e7, 0, 0, "200", "placement tries per cluster"},
    {"settle", "rest_speed", K_DOUBLE, F(rest_speed), 0, INF, 1, 0, "0.01", "m/s"},
    {"settle", "hold_time", K_DOUBLE, F(hold_time), 0, INF, 0, 0, "0.2", "s every cluster must stay below rest_speed"},
    {"settle", "max_time", K_DOUBLE, F(settle_max_time), 0, INF, 1, 0, "20", "s after filling ends"},
    {"discharge", "arch_time", K_DOUBLE, F(arch_time), 0, INF, 1, 0, "5", "s with nothing leaving that ends the run as an arch"},
    {"discharge", "max_time", K_DOUBLE, F(discharge_max_time), 0, INF, 0, 0, "0", "s after opening that end the run, 0: none"},
    {"discharge", "layers", K_INT, F(layers), 1, 1000, 0, 0, "8", "horizontal layers of the settled bed"},
    {"health", "max_overlap", K_DOUBLE, F(max_overlap), 0, 2, 1, 0, "0.9", "largest overlap / radius before the run stops"},
    {"health", "max_speed", K_DOUBLE, F(max_speed), 0, INF, 1, 0, "100", "m/s, largest cluster speed before the run stops"},
};
/* clang-format on */
#define NKEYS (sizeof keys / sizeof keys[0])

/* ---- line numbers ---------------------------------------------------------- */

/* inih reads a line in pieces of at most INI_MAX_LINE - 2 characters (its
 * buffer holds the newline and the NUL too): the rest of a longer line would
 * be read as a line of its own (a comment's tail as a key), and every line
 * number after it would be off by one. Longer lines are refused instead. */
#define MAX_LINE (INI_MAX_LINE - 2)

typedef struct {
    char section[MAX_LINE + 1], key[MAX_LINE + 1];
    int line;
    int section_line;   /* line of its [section] header, 0 if none */
} keyline;

typedef struct {
    tg_case *c;
    const char *file;
    keyline *lines;
    int nlines;
    int cur;            /* handler calls come in file order: index into lines */
    int failed;
    tg_error *err;
    char **overrides;   /* --set entries, which win over the file's lines */
    int noverrides;
    int section_line;   /* header line of the section of the current key */
    int given[NKEYS];   /* per key: the file line that gave it, -1: --set, 0: not given */
} parse_ctx;

static void trim(char *s)
{
    char *p = s;
    while (isspace((unsigned char)*p)) p++;
    memmove(s, p, strlen(p) + 1);
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
}

/* The lines of "key = value" entries, in order, as inih will report them. */
static int scan_lines(const char *text, keyline **out)
{
    int cap = 64, n = 0, line = 0;
    keyline *kl = malloc((size_t)cap * sizeof *kl);
    char section[64] = "";
    int sline = 0;
    const char *p = text;
    while (kl && *p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        char buf[MAX_LINE + 1];
        if (len >= sizeof buf) len = sizeof buf - 1; /* longer lines are refused before */
        memcpy(buf, p, len);
        buf[len] = '\0';
        line++;
        trim(buf);
        if (buf[0] == '[') {
            char *rb = strchr(buf, ']');
            if (rb) *rb = '\0';
            snprintf(section, sizeof section, "%s", buf + 1);
            trim(section);
            sline = line;
        } else if (buf[0] && buf[0] != ';' && buf[0] != '#') {
            char *eq = strpbrk(buf, "=:");
            if (eq) {
                *eq = '\0';
                trim(buf);
                if (n == cap) {
                    cap *= 2;
                    keyline *nk = realloc(kl, (size_t)cap * sizeof *kl);
                    if (!nk) { free(kl); return -1; }
                    kl = nk;
                }
                snprintf(kl[n].section, sizeof kl[n].section, "%s", section);
                snprintf(kl[n].key, sizeof kl[n].key, "%s", buf);
                kl[n].line = line;
                kl[n].section_line = sline;
                n++;
            }
        }
        p = e ? e + 1 : p + len;
    }
    *out = kl;
    return kl ? n : -1;
}

/* The line of a key, 0 if it is not in the file, -1 if --set gave it. */
static int line_of(const parse_ctx *x, const char *section, const char *key)
{
    char want[160];
    snprintf(want, sizeof want, "%s.%s=", section, key);
    for (int k = 0; k < x->noverrides; k++)
        if (!strncmp(x->overrides[k], want, strlen(want)))
            return -1;
    for (int k = x->nlines - 1; k >= 0; k--)
        if (!strcmp(x->lines[k].section, section) && !strcmp(x->lines[k].key, key))
            return x->lines[k].line;
    return 0;
}

/* ---- values ------------------------------------------------------------- */

static void range_text(const keydef *k, char *buf, size_t n)
{
    if (k->type == K_ENUM) {
        snprintf(buf, n, "one of: top, follow");
        return;
    }
    char lo[32], hi[32];
    snprintf(lo, sizeof lo, "%g", k->lo);
    if (k->hi >= INF) snprintf(hi, sizeof hi, "inf");
    else snprintf(hi, sizeof hi, "%g", k->hi);
    snprintf(buf, n, "%s%s, %s%s", k->lo_open ? "(" : "[", lo, hi, k->hi_open || k->hi >= INF ? ")" : "]");
}

static int levenshtein(const char *a, const char *b)
{
    int la = (int)strlen(a), lb = (int)strlen(b);
    if (la > 63 || lb > 63) return 99;
    int d[64][64];
    for (int i = 0; i <= la; i++) d[i][0] = i;
    for (int j = 0; j <= lb; j++) d[0][j] = j;
    for (int i = 1; i <= la; i++)
        for (int j = 1; j <= lb; j++) {
            int c = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < c) c = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < c) c = d[i][j - 1] + 1;
            d[i][j] = c;
        }
    return d[la][lb];
}

static void fail_at(parse_ctx *x, int line, const char *fmt, ...)
{
    if (x->failed)
        return;
    x->failed = 1;
    char where[1100];
    if (line < 0) snprintf(where, sizeof where, "--set: ");
    else if (line > 0) snprintf(where, sizeof where, "%s:%d: ", x->file, line);
    else snprintf(where, sizeof where, "%s: ", x->file);
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(x->err->msg, sizeof x->err->msg, "%s%s", where, msg);
    x->err->code = TG_EINPUT;
}

static int parse_shapes(parse_ctx *x, int line, const char *value)
{
    tg_case *c = x->c;
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", value);
    c->nshapes = 0;
    /* split on commas outside parentheses: u(2:6,90) 0.5, z(2:6,0) 0.5 */
    char *toks[64];
    int ntok = 0, depth = 0;
    toks[ntok++] = buf;
    for (char *q = buf; *q; q++) {
        if (*q == '(') depth++;
        else if (*q == ')') depth--;
        else if (*q == ',' && depth == 0 && ntok < 64) {
            *q = '\0';
            toks[ntok++] = q + 1;
        }
    }
    for (int t = 0; t < ntok; t++) {
        char *tok = toks[t];
        trim(tok);
        if (!*tok) continue;
        if (c->nshapes == TG_MAX_SHAPES) {
            fail_at(x, line, "[particles] shapes: at most %d shapes", TG_MAX_SHAPES);
            return 0;
        }
        double frac = 1.0;
        char *sp = strrchr(tok, ' ');
        if (sp && !strchr(sp, ')')) {
            char *end;
            frac = strtod(sp + 1, &end);
            if (end == sp + 1 || *end) {
                fail_at(x, line, "[particles] shapes: '%s' is not a fraction; write SHAPE [fraction]", sp + 1);
                return 0;
            }
            if (!(frac > 0.0 && frac <= 1.0)) {
                fail_at(x, line, "[particles] shapes: fraction %g of %.*s must be in (0, 1]", frac, (int)(sp - tok), tok);
                return 0;
            }
            *sp = '\0';
            trim(tok);
        }
        if (strlen(tok) >= sizeof c->shape[0]) {
            fail_at(x, line, "[particles] shapes: '%.40s...' is longer than %zu characters", tok, sizeof c->shape[0] - 1);
            return 0;
        }
        snprintf(c->shape[c->nshapes], sizeof c->shape[0], "%s", tok);
        c->fraction[c->nshapes] = frac;
        c->nshapes++;
    }
    if (c->nshapes == 0) {
        fail_at(x, line, "[particles] shapes: missing value; e.g. shapes = u(2:6,90)");
        return 0;
    }
    return 1;
}

static int set_value(parse_ctx *x, const keydef *k, const char *value, int line)
{
    char v[2048];
    snprintf(v, sizeof v, "%s", value ? value : "");
    trim(v);
    char range[96];
    range_text(k, range, sizeof range);
    if (!v[0]) {
        fail_at(x, line, "[%s] %s: missing value (allowed: %s)", k->section, k->key,
                k->type == K_STRING || k->type == K_SHAPES ? "text" : range);
        return 0;
    }
    char *base = (char *)x->c;
    switch (k->type) {
    case K_STRING:
        if (strlen(v) >= sizeof x->c->name) {
            fail_at(x, line, "[%s] %s: longer than %zu characters", k->section, k->key, sizeof x->c->name - 1);
            return 0;
        }
        snprintf(base + k->off, sizeof x->c->name, "%s", v);
        return 1;
    case K_SHAPES:
        return parse_shapes(x, line, v);
    case K_ENUM:
        if (!strcmp(v, "top")) *(int *)(base + k->off) = 0;
        else if (!strcmp(v, "follow")) *(int *)(base + k->off) = 1;
        else {
            fail_at(x, line, "[%s] %s = %s: must be %s", k->section, k->key, v, range);
            return 0;
        }
        return 1;
    default: break;
    }
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (end == v || *end || errno == ERANGE || !isfinite(d)) {
        fail_at(x, line, "[%s] %s = %s: not a number (allowed: %s)", k->section, k->key, v, range);
        return 0;
    }
    if ((k->type == K_INT || k->type == K_LONG) && d != floor(d)) {
        fail_at(x, line, "[%s] %s = %s: must be a whole number in %s", k->section, k->key, v, range);
        return 0;
    }
    int bad = (k->lo_open ? d <= k->lo : d < k->lo) || (k->hi < INF && (k->hi_open ? d >= k->hi : d > k->hi));
    if (bad) {
        fail_at(x, line, "[%s] %s = %s: out of range, allowed %s%s%s", k->section, k->key, v, range,
                k->doc[0] ? " (" : "", k->doc[0] ? k->doc : "");
        if (k->doc[0]) strncat(x->err->msg, ")", sizeof x->err->msg - strlen(x->err->msg) - 1);
        return 0;
    }
    if (k->type == K_DOUBLE) *(double *)(base + k->off) = d;
    else if (k->type == K_INT) *(int *)(base + k->off) = (int)d;
    else *(long *)(base + k->off) = (long)d;
    return 1;
}

static const keydef *find_key(const char *section, const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(keys[i].section, section) && !strcmp(keys[i].key, key))
            return &keys[i];
    return NULL;
}

/* A key from the file (line > 0) or from --set (line -1). Each may give a
 * key once; --set then wins over the file. */
static int apply(parse_ctx *x, const char *section, const char *name, const char *value, int line)
{
    const keydef *k = find_key(section, name);
    if (k) {
        int *given = &x->given[k - keys];
        if (line < 0 && *given < 0) {
            fail_at(x, line, "[%s] %s given twice", section, name);
            return 0;
        }
        if (line >= 0 && *given > 0) {
            fail_at(x, line, "[%s] %s given again (first at line %d)", section, name, *given);
            return 0;
        }
        *given = line;
        return set_value(x, k, value, line);
    }
    int known_section = 0;
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(keys[i].section, section)) known_section = 1;
    /* nearest "section.key" */
    char want[160], best[160] = "";
    snprintf(want, sizeof want, "%s.%s", section, name);
    int bestd = 99;
    for (size_t i = 0; i < NKEYS; i++) {
        char cand[160];
        snprintf(cand, sizeof cand, "%s.%s", keys[i].section, keys[i].key);
        int d = known_section && strcmp(keys[i].section, section) ? 99 : levenshtein(want, cand);
        if (!known_section) d = levenshtein(section, keys[i].section);
        if (d < bestd) { bestd = d; snprintf(best, sizeof best, "%s", cand); }
    }
    if (!known_section) {
        char sec[80];
        snprintf(sec, sizeof sec, "%s", best);
        char *dot = strchr(sec, '.');
        if (dot) *dot = '\0';
        fail_at(x, x->section_line > 0 ? x->section_line : line,
                "unknown section [%s]; did you mean [%s]?", section, sec);
    } else {
        const char *dot = strchr(best, '.');
        fail_at(x, line, "[%s] unknown key '%s'; did you mean '%s'?", section, name, dot ? dot + 1 : best);
    }
    return 0;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *x = user;
    int line = 0;
    /* inih calls back in file order, one call per key line */
    while (x->cur < x->nlines && strcmp(x->lines[x->cur].key, name)) x->cur++;
    x->section_line = 0;
    if (x->cur < x->nlines) {
        x->section_line = x->lines[x->cur].section_line;
        line = x->lines[x->cur++].line;
    }
    if (x->failed) return 1;
    return apply(x, section, name, value, line);
}

/* ---- cross-key checks ------------------------------------------------------- */

static void cross_checks(parse_ctx *x)
{
    tg_case *c = x->c;
    if (x->failed) return;
    if (!(c->outlet_diameter < c->bed_diameter)) {
        fail_at(x, line_of(x, "vessel", "outlet_diameter"),
                "[vessel] outlet_diameter = %g: must be narrower than the bed, allowed (0, %g) m (vessel.diameter)",
                c->outlet_diameter, c->bed_diameter);
        return;
    }
    double G = c->particle.E / (2.0 * (1.0 + c->particle.nu));
    double tr = M_PI * c->radius * sqrt(c->particle.density / G) / (0.1631 * c->particle.nu + 0.8766);
    if (c->dt > c->max_dt_rayleigh * tr) {
        fail_at(x, line_of(x, "time", "dt"),
                "[time] dt = %g: too large, allowed (0, %.4g] s = %g of the Rayleigh time %.4g s "
                "(time.max_dt_rayleigh)",
                c->dt, c->max_dt_rayleigh * tr, c->max_dt_rayleigh, tr);
        return;
    }
    double sum = 0.0;
    for (int k = 0; k < c->nshapes; k++) sum += c->fraction[k];
    if (c->nshapes > 1 && fabs(sum - 1.0) > 1e-6) {
        fail_at(x, line_of(x, "particles", "shapes"),
                "[particles] shapes: fractions add up to %g, must add up to 1", sum);
        return;
    }
    double bound = 0.0; /* the largest bounding radius, and of which shape */
    int widest = 0;
    for (int k = 0; k < c->nshapes; k++) {
        tg_shape *s;
        tg_error e = {0};
        if (tg_shape_create(c->shape[k], c->radius, c->particle.density, &s, &e) != TG_OK) {
            fail_at(x, line_of(x, "particles", "shapes"), "[particles] shapes: %s", e.msg);
            return;
        }
        double width = 2.0 * s->bound_radius;
        if (s->bound_radius > bound) {
            bound = s->bound_radius;
            widest = k;
        }
        tg_shape_free(s);
        if (width >= c->bed_diameter) {
            fail_at(x, line_of(x, "particles", "shapes"),
                    "[particles] shapes: %s is %.3g m across, wider than the bed (%.3g m)",
                    c->shape[k], width, c->bed_diameter);
            return;
        }
    }
    /* Removal tests the centre of mass: a shallower depth would take away a
     * cluster whose upper spheres are still in the outlet, in contact with
     * the bed and the cone (docs/model.md, removal). */
    if (c->remove_depth < bound) {
        fail_at(x, line_of(x, "vessel", "remove_depth"),
                "[vessel] remove_depth = %g: clusters would be removed while part of one is still "
                "above the outlet, allowed [%.4g, inf) m (the bounding radius of %s)",
                c->remove_depth, bound, c->shape[widest]);
        return;
    }
    if (c->nshapes == 1) c->fraction[0] = 1.0;
}

extern const char tg_quick_ini[];

const char *tg_case_default_text(void) { return tg_quick_ini; }

static char *read_all(const char *path, tg_error *err)
{
    FILE *f = fopen(path, "rb");
    struct stat st;
    if (!f || fstat(fileno(f), &st) != 0) {
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg, "%s: cannot open: %s", path, strerror(errno));
        if (f) fclose(f);
        return NULL;
    }
    if (S_ISDIR(st.st_mode)) {
        fclose(f);
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg, "%s: is a folder, not a case file", path);
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf && (got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 == cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) { free(buf); buf = NULL; }
            else buf = nb;
        }
    }
    int bad = ferror(f), e = errno;
    fclose(f);
    if (!buf) {
        err->code = TG_ENOMEM;
        snprintf(err->msg, sizeof err->msg, "out of memory");
        return NULL;
    }
    if (bad) {
        free(buf);
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg, "%s: cannot read: %s", path, strerror(e));
        return NULL;
    }
    buf[n] = '\0';
    if (memchr(buf, '\0', n)) {
        free(buf);
        err->code = TG_EINPUT;
        snprintf(err->msg, sizeof err->msg, "%s: not a text file (contains a NUL byte)", path);
        return NULL;
    }
    return buf;
}

/* The first line longer than MAX_LINE characters (as inih reads it, after
 * normalise), 0 if none; *len: its length. */
static int long_line(const char *text, size_t *len)
{
    int line = 1;
    for (const char *p = text;; line++) {
        *len = strcspn(p, "\n");
        if (*len > MAX_LINE) return line;
        if (!p[*len]) return 0;
        p += *len + 1;
    }
}

/* In place, keeping every line where it is: drops a UTF-8 byte order mark,
 * the \r of \r\n line ends, and indentation (inih would read an indented
 * line as the continuation of the key above; no key takes several lines). */
static void normalise(char *text)
{
    const char *r = text;
    if (!strncmp(r, "\xEF\xBB\xBF", 3)) r += 3;
    char *w = text;
    int bol = 1;
    for (; *r; r++) {
        if (bol && (*r == ' ' || *r == '\t')) continue;
        if (*r == '\r' && r[1] == '\n') continue;
        bol = *r == '\n';
        *w++ = *r;
    }
    *w = '\0';
}

/* The one key a case must give: the defaults are the paper's bed, 27,000
 * clusters and 90 s, so an empty or wrong file would otherwise start that. */
static void check_required(parse_ctx *x, int nkeys_in_file)
{
    const keydef *k = find_key("particles", "count");
    if (x->failed || x->given[k - keys])
        return;
    fail_at(x, 0, "%s; a case needs at least [particles] count (the number of clusters to insert; "
            "`tangle keys` lists the other keys and their defaults)",
            nkeys_in_file ? "[particles] count not given" : "no settings");
}

tg_status tg_case_load(const char *path, int noverrides, char **overrides, tg_case *out, tg_error *err)
{
    memset(out, 0, sizeof *out);
    parse_ctx x = {out, "(defaults)", NULL, 0, 0, 0, err, overrides, noverrides, 0, {0}};
    for (size_t i = 0; i < NKEYS; i++)
        set_value(&x, &keys[i], keys[i].def, 0);
    if (x.failed) return TG_EINPUT; /* a bad default is a bug; the message says which */

    char *text = path ? read_all(path, err) : strdup(tg_quick_ini);
    if (!text) return err->code ? err->code : TG_ENOMEM;
    snprintf(out->path, sizeof out->path, "%s", path ? path : "(embedded quick.ini)");
    x.file = out->path;
    normalise(text);
    size_t len;
    int ll = long_line(text, &len);
    if (ll) {
        free(text);
        fail_at(&x, ll, "line longer than %d characters (it has %zu)", MAX_LINE, len);
        return TG_EINPUT;
    }
    int nl = scan_lines(text, &x.lines);
    if (nl < 0) { free(text); err->code = TG_ENOMEM; snprintf(err->msg, sizeof err->msg, "out of memory"); return TG_ENOMEM; }
    x.nlines = nl;
    int rc = ini_parse_string(text, handler, &x);
    free(text);
    if (rc != 0 && !x.failed)
        fail_at(&x, rc, "syntax error: expected '[section]' or 'key = value'");
    x.section_line = 0; /* --set has no section header line */
    for (int k = 0; k < noverrides && !x.failed; k++) {
        char buf[2048];
        snprintf(buf, sizeof buf, "%s", overrides[k]);
        char *eq = strchr(buf, '='), *dot = strchr(buf, '.');
        if (!eq || !dot || dot > eq || dot == buf || dot + 1 == eq) {
            fail_at(&x, -1, "'%s': expected section.key=value", overrides[k]);
        } else {
            *eq = '\0';
            *dot = '\0';
            apply(&x, buf, dot + 1, eq + 1, -1);
        }
    }
    check_required(&x, nl);
    cross_checks(&x);
    free(x.lines);
    out->wall.density = out->particle.density;
    return x.failed ? TG_EINPUT : TG_OK;
}

/* For docs and `tangle keys`: one line per key. */
void tg_case_print_keys(FILE *f)
{
    const char *sec = "";
    for (size_t i = 0; i < NKEYS; i++) {
        if (strcmp(sec, keys[i].section)) {
            fprintf(f, "[%s]\n", keys[i].section);
            sec = keys[i].section;
        }
        char range[96];
        range_text(&keys[i], range, sizeof range);
        fprintf(f, "  %-20s default %-12s %s%s%s\n", keys[i].key, keys[i].def,
                keys[i].type == K_STRING || keys[i].type == K_SHAPES ? "" : range,
                keys[i].doc[0] ? "  " : "", keys[i].doc);
    }
}

char *tg_case_to_text(const tg_case *c)
{
    size_t cap = 8192, n = 0;
    char *s = malloc(cap);
    const char *sec = "";
    const char *base = (const char *)c;
    for (size_t i = 0; s && i < NKEYS; i++) {
        const keydef *k = &keys[i];
        char val[2300];
        switch (k->type) {
        case K_STRING: snprintf(val, sizeof val, "%s", base + k->off); break;
        case K_ENUM: snprintf(val, sizeof val, "%s", *(const int *)(base + k->off) ? "follow" : "top"); break;
        case K_INT: snprintf(val, sizeof val, "%d", *(const int *)(base + k->off)); break;
        case K_LONG: snprintf(val, sizeof val, "%ld", *(const long *)(base + k->off)); break;
        case K_DOUBLE: snprintf(val, sizeof val, "%.17g", *(const double *)(base + k->off)); break;
        case K_SHAPES: {
            size_t m = 0;
            val[0] = '\0';
            for (int j = 0; j < c->nshapes && m < sizeof val; j++)
                m += (size_t)snprintf(val + m, sizeof val - m, "%s%s %.17g", j ? ", " : "", c->shape[j],
                                      c->fraction[j]);
            break;
        }
        }
        char line[2600];
        int w = 0;
        if (strcmp(sec, k->section)) {
            w = snprintf(line, sizeof line, "%s[%s]\n", i ? "\n" : "", k->section);
            sec = k->section;
        }
        w += snprintf(line + w, sizeof line - (size_t)w, "%s = %s\n", k->key, val);
        if (n + (size_t)w + 1 > cap) {
            char *ns = realloc(s, cap *= 2);
            if (!ns) {
                free(s);
                return NULL;
            }
            s = ns;
        }
        memcpy(s + n, line, (size_t)w + 1);
        n += (size_t)w;
    }
    return s;
}

/* Keys that change how a run goes, not what it computes (results are the
 * same bits at any thread count and with any checkpoint or snapshot
 * interval: docs/restart.md): left out of the case's hash. */
static int hashed(const char *line)
{
    static const char *skip[] = {"threads = ", "progress_interval = ", "checkpoint_interval = ",
                                 "snapshot_interval = "};
    for (size_t k = 0; k < sizeof skip / sizeof *skip; k++)
        if (!strncmp(line, skip[k], strlen(skip[k])))
            return 0;
    return 1;
}

uint64_t tg_case_hash(const tg_case *c)
{
    char *text = tg_case_to_text(c);
    if (!text)
        return 0;
    uint64_t h = TG_FNV_START;
    for (char *p = text; *p;) {
        char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) + 1 : strlen(p);
        if (hashed(p))
            h = tg_fnv1a(h, p, n);
        p += n;
    }
    free(text);
    return h;
}
