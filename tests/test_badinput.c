/* Bad input stops before any work (SPEC §3): one case file per class of
 * mistake, each a copy of the default case (cases/quick.ini, as embedded)
 * with one line changed, run as `tangle run CASE -o OUT`. For each:
 *   - exit status 2;
 *   - stderr names the file and the line ("PATH:LINE:", the changed line:
 *     for an unknown section its [section] header), the key and the
 *     allowed range or what would be right (the exact texts are listed in
 *     the table below; the bed diameter and the largest dt they state are
 *     computed here from the default case, the Rayleigh time independently
 *     of config.c);
 *   - the output folder is untouched: not created if it did not exist, and
 *     if it existed with a sentinel file in it, the same names, sizes,
 *     mtimes and contents afterwards.
 * Classes: unknown section and unknown key (with the nearest valid name:
 * "did you mean"), missing value, text where a number is expected, a
 * fraction where a whole number is expected, restitution outside (0, 1],
 * Poisson's ratio outside (-1, 0.5), dt <= 0, dt above the stated fraction
 * of the Rayleigh time, an outlet not narrower than the bed, a custom
 * cluster (file:) whose spheres are not connected, one with two coinciding
 * spheres, a line that is not 'key = value', and a bad --set value (named
 * as --set). An indented key line must be read as the key it is (or be
 * refused naming its own line), never silently glued to the key above.
 * Finally `tangle run CASE --check` accepts every case under cases/.
 */
#include "check.h"
#include "spawn_util.h"
#include "tangle.h"

static char base[2048];

/* Runs with a time limit: a case that is not refused would start a long run. */
static int run_limited(const tg_args *a, const char *out_path, const char *err_path, double limit)
{
    pid_t pid = tg_spawn(a, out_path, err_path);
    if (pid < 0)
        return -1;
    double t0 = tg_wall_now();
    for (;;) {
        int st;
        pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
        if (r < 0 && errno != EINTR)
            return -1;
        if (tg_wall_now() - t0 > limit) {
            printf("     (still running after %.0f s: killed; the case was not refused)\n", limit);
            kill(pid, SIGKILL);
            tg_wait(pid);
            return -2;
        }
        tg_sleep(0.005);
    }
}

/* A copy of text with one line replaced: the header of [section] if key is
 * NULL, else the first "key = ..." line in [section]. *line: its number. */
static char *edit(const char *text, const char *section, const char *key, const char *repl, int *line)
{
    size_t n = strlen(text);
    char *out = malloc(n + strlen(repl) + 2);
    char cur[64] = "";
    int ln = 0, done = 0;
    size_t o = 0;
    *line = 0;
    for (const char *p = text; *p;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        ln++;
        const char *q = p;
        while (q < p + len && (*q == ' ' || *q == '\t')) q++;
        int hit = 0;
        if (*q == '[') {
            const char *rb = memchr(q, ']', len - (size_t)(q - p));
            snprintf(cur, sizeof cur, "%.*s", rb ? (int)(rb - q - 1) : 0, q + 1);
            hit = !key && !strcmp(cur, section);
        } else if (key && !strcmp(cur, section)) {
            size_t kl = strlen(key);
            const char *r = q + kl;
            while (*r == ' ' || *r == '\t') r++;
            hit = !strncmp(q, key, kl) && *r == '=';
        }
        if (hit && !done) {
            o += (size_t)sprintf(out + o, "%s\n", repl);
            *line = ln;
            done = 1;
        } else {
            memcpy(out + o, p, len);
            o += len;
            out[o++] = '\n';
        }
        p = e ? e + 1 : p + len;
    }
    out[o] = '\0';
    if (!done && key) {
        /* the key is not in the default case: add it, with its section */
        char *more = malloc(o + strlen(section) + strlen(repl) + 8);
        sprintf(more, "%s[%s]\n%s\n", out, section, repl);
        free(out);
        out = more;
        *line = ln + 2;
    }
    return out;
}

/* In repl and need, {DIR} stands for the work folder, and {D}, {DW},
 * {DTBAD}, {DTMAX} for numbers taken from the default case (see main): its
 * bed diameter D, D + 0.1 m, three times the largest dt it allows, and that
 * largest dt (max_dt_rayleigh times the Rayleigh time, computed here). */
typedef struct {
    const char *name;            /* also the case file's name */
    const char *section, *key;   /* the line changed; key NULL: the header */
    const char *repl;            /* its new text */
    const char *need[4];         /* texts the message must contain */
} bad_case;

static const bad_case cases[] = {
    {"unknown-section", "fill", NULL, "[fil]", {"unknown section [fil]", "did you mean [fill]"}},
    {"unknown-key", "particles", "count", "cout = 1000", {"[particles]", "unknown key 'cout'", "did you mean 'count'"}},
    {"missing-value", "time", "dt", "dt =", {"[time] dt", "missing value", "(0, inf)"}},
    {"text-for-number", "particles", "count", "count = many", {"[particles] count = many", "not a number", "[1, 1e+08]"}},
    {"fraction-for-whole", "particles", "count", "count = 10.5", {"[particles] count = 10.5", "whole number", "[1, 1e+08]"}},
    {"restitution-zero", "material", "restitution", "restitution = 0", {"[material] restitution = 0", "out of range", "(0, 1]"}},
    {"restitution-above-1", "material", "restitution", "restitution = 1.5", {"[material] restitution = 1.5", "out of range", "(0, 1]"}},
    {"poisson-0.5", "material", "poisson_ratio", "poisson_ratio = 0.5", {"[material] poisson_ratio = 0.5", "out of range", "(-1, 0.5)"}},
    {"poisson-minus-1", "material", "poisson_ratio", "poisson_ratio = -1", {"[material] poisson_ratio = -1", "out of range", "(-1, 0.5)"}},
    {"dt-zero", "time", "dt", "dt = 0", {"[time] dt = 0", "out of range", "(0, inf)"}},
    {"dt-negative", "time", "dt", "dt = -1e-5", {"[time] dt = -1e-5", "out of range", "(0, inf)"}},
    {"dt-above-rayleigh", "time", "dt", "dt = {DTBAD}", {"[time] dt = {DTBAD}: too large", "allowed (0, {DTMAX}] s", "Rayleigh time", "time.max_dt_rayleigh"}},
    {"outlet-as-wide", "vessel", "outlet_diameter", "outlet_diameter = {D}", {"[vessel] outlet_diameter = {D}", "narrower than the bed", "allowed (0, {D})"}},
    {"outlet-wider", "vessel", "outlet_diameter", "outlet_diameter = {DW}", {"[vessel] outlet_diameter = {DW}", "narrower than the bed", "allowed (0, {D})"}},
    {"disconnected-cluster", "particles", "shapes", "shapes = file:{DIR}/disconnected.txt", {"[particles] shapes", "disconnected.txt", "not form one connected cluster", "touch or overlap"}},
    {"coinciding-spheres", "particles", "shapes", "shapes = file:{DIR}/coinciding.txt", {"[particles] shapes", "coinciding.txt", "spheres 2 and 3 coincide", "its own centre"}},
    {"remove-in-outlet", "vessel", "remove_depth", "remove_depth = 0.001", {"[vessel] remove_depth = 0.001", "still above the outlet", "allowed [{BR}, inf) m", "bounding radius of"}},
    {"not-key-value", "time", "dt", "dt", {"expected '[section]' or 'key = value'"}},
};
#define NCASES (sizeof cases / sizeof cases[0])

static char val_D[32], val_DW[32], val_DTBAD[32], val_DTMAX[32], val_BR[32];

/* Replaces the {NAME} tokens of in (see bad_case). */
static void subst(char *out, size_t n, const char *in)
{
    static const struct { const char *tok; const char *val; } t[] = {
        {"{DIR}", base}, {"{BR}", val_BR}, {"{DW}", val_DW}, {"{D}", val_D}, {"{DTBAD}", val_DTBAD}, {"{DTMAX}", val_DTMAX},
    };
    size_t o = 0;
    while (*in && o + 1 < n) {
        size_t k, nt = sizeof t / sizeof t[0];
        for (k = 0; k < nt; k++)
            if (!strncmp(in, t[k].tok, strlen(t[k].tok)))
                break;
        if (k < nt) {
            o += (size_t)snprintf(out + o, n - o, "%s", t[k].val);
            if (o >= n) o = n - 1;
            in += strlen(t[k].tok);
        } else {
            out[o++] = *in++;
        }
    }
    out[o] = '\0';
}

/* Numbers of the default case that the messages must state. */
static int default_numbers(void)
{
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(NULL, 0, NULL, &c, &err) != TG_OK) {
        printf("FAIL the default case does not load: %s\n", err.msg);
        tg_check_failures++;
        return -1;
    }
    /* Rayleigh time of the element sphere, as docs/model.md states it */
    double G = c.particle.E / (2.0 * (1.0 + c.particle.nu));
    double tr = M_PI * c.radius * sqrt(c.particle.density / G) / (0.1631 * c.particle.nu + 0.8766);
    double dtmax = c.max_dt_rayleigh * tr;
    snprintf(val_D, sizeof val_D, "%g", c.bed_diameter);
    snprintf(val_DW, sizeof val_DW, "%g", c.bed_diameter + 0.1);
    snprintf(val_DTBAD, sizeof val_DTBAD, "%g", 3.0 * dtmax);
    snprintf(val_DTMAX, sizeof val_DTMAX, "%.4g", dtmax);
    /* the largest bounding radius of the default shapes, from their sphere
     * centres and radii (not tg_shape's own figure) */
    double br = 0.0;
    for (int k = 0; k < c.nshapes; k++) {
        tg_shape *s;
        tg_error e = {0};
        if (tg_shape_create(c.shape[k], c.radius, c.particle.density, &s, &e) != TG_OK) {
            printf("FAIL default shape %s: %s\n", c.shape[k], e.msg);
            tg_check_failures++;
            return -1;
        }
        for (int i = 0; i < s->n; i++) {
            const double *q = s->pos + 3 * i;
            double r = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) + s->rad[i];
            br = r > br ? r : br;
        }
        tg_shape_free(s);
    }
    snprintf(val_BR, sizeof val_BR, "%.4g", br);
    printf("     default case: bed %s m, largest dt %s s (%g of the Rayleigh time %.4g s)\n", val_D, val_DTMAX,
           c.max_dt_rayleigh, tr);
    return 0;
}

static void write_sphere_files(void)
{
    char p[4096];
    /* two spheres of R = 15 mm, 100 mm apart: not touching */
    snprintf(p, sizeof p, "%s/disconnected.txt", base);
    const char *d = "# x y z radius (m)\n0 0 0 0.015\n0.1 0 0 0.015\n";
    tg_write_file(p, d, strlen(d));
    /* a touching pair and a third sphere on top of the second */
    snprintf(p, sizeof p, "%s/coinciding.txt", base);
    const char *c = "# x y z radius (m)\n0 0 0 0.015\n0.03 0 0 0.015\n0.03 0 0 0.015\n";
    tg_write_file(p, c, strlen(c));
}

/* Runs `tangle run path -o OUT` into no folder and into a folder with a
 * sentinel file; checks exit status 2, that the message holds where
 * ("PATH:LINE:") and each of need[0..nneed), and that nothing was written. */
static void expect_refused(const char *name, const char *path, const char *where, int nneed,
                           const char need[][512], const char *shown)
{
    char out[4096], errp[4096], what[1024];
    for (int variant = 0; variant < 2; variant++) {
        snprintf(out, sizeof out, "%s/out-%s-%d", base, name, variant);
        if (variant == 1) {
            mkdir(out, 0777);
            char s[4200];
            snprintf(s, sizeof s, "%s/sentinel.txt", out);
            tg_write_file(s, "keep me\n", 8);
            tg_sleep(0.01); /* so that a rewrite would show in the mtime */
        }
        tg_dirstate before, after;
        tg_dirstate_take(&before, out);
        snprintf(errp, sizeof errp, "%s/%s.stderr", base, name);
        tg_args a = {0};
        tg_args_run(&a, path, out, 0, NULL);
        int rc = run_limited(&a, NULL, errp, 30.0);
        tg_args_free(&a);
        tg_dirstate_take(&after, out);
        char *msg = tg_read_file(errp, NULL);
        const char *v = variant ? "existing folder" : "no folder";
        if (variant == 0)
            printf("     %s (%s): %s", name, shown, msg && msg[0] ? msg : "(no stderr)\n");
        snprintf(what, sizeof what, "%s (%s): exit status", name, v);
        CHECK_ABS(what, rc, 2, 0);
        snprintf(what, sizeof what, "%s (%s): message names the file and line '%s'", name, v, where);
        CHECK(what, msg && strstr(msg, where));
        for (int k = 0; k < nneed; k++) {
            snprintf(what, sizeof what, "%s (%s): message says '%s'", name, v, need[k]);
            CHECK(what, msg && strstr(msg, need[k]));
        }
        if (variant == 0) {
            snprintf(what, sizeof what, "%s (%s): output folder not created", name, v);
            CHECK(what, !tg_exists(out));
        } else {
            snprintf(what, sizeof what, "%s (%s): output folder and its sentinel file untouched", name, v);
            CHECK(what, tg_dirstate_same(&before, &after));
        }
        free(msg);
    }
}

static void run_bad(const bad_case *b)
{
    char repl[4096], path[4096], need[4][512];
    int nneed = 0;
    subst(repl, sizeof repl, b->repl);
    for (; nneed < 4 && b->need[nneed]; nneed++)
        subst(need[nneed], sizeof need[nneed], b->need[nneed]);
    int line;
    char *text = edit(tg_case_default_text(), b->section, b->key, repl, &line);
    if (!line) {
        printf("FAIL %s: the line to change was not found in the default case\n", b->name);
        tg_check_failures++;
        free(text);
        return;
    }
    snprintf(path, sizeof path, "%s/%s.ini", base, b->name);
    tg_write_file(path, text, strlen(text));
    free(text);
    char where[4200], shown[4200];
    snprintf(where, sizeof where, "%s:%d:", path, line);
    snprintf(shown, sizeof shown, "line %d: '%s'", line, repl);
    expect_refused(b->name, path, where, nneed, need, shown);
}

/* Whole files that are not a case. In text, '@' stands for pad copies of
 * padc (long lines). line: the line the message must name, 0: it names the
 * file only ("PATH: "). text NULL: the case path is a folder. */
typedef struct {
    const char *name, *text;
    int pad;
    char padc;
    int line;
    const char *need[3];
} bad_file;

static const bad_file files[] = {
    /* the same key twice in one section, and in a section opened again */
    {"key-twice", "[run]\nname = twice\n[time]\ndt = 5e-5\ndt = 1e-4\n[particles]\ncount = 5\n", 0, 0, 5,
     {"[time] dt given again (first at line 4)"}},
    {"section-twice", "[time]\ndt = 5e-5\n[particles]\ncount = 5\n[time]\ndt = 1e-4\n", 0, 0, 6,
     {"[time] dt given again (first at line 2)"}},
    /* no settings: the defaults alone are the paper's 27,000 clusters */
    {"empty", "", 0, 0, 0, {"no settings", "a case needs at least [particles] count"}},
    {"only-comments", "; my case\n# to be written\n\n[run]\n", 0, 0, 0,
     {"no settings", "a case needs at least [particles] count"}},
    {"no-count", "[run]\nname = nocount\n[time]\ndt = 5e-5\n", 0, 0, 0,
     {"[particles] count not given", "a case needs at least [particles] count"}},
    {"folder", NULL, 0, 0, 0, {"is a folder, not a case file"}},
    /* inih reads a long line in pieces: the message named the line after
     * it ("syntax error" at line 3), and a comment's tail was read as a key */
    {"long-line", "[run]\nname = @\nseed = 2\n[particles]\ncount = 5\n", 5000, 'x', 2,
     {"line longer than 198 characters (it has 5007)"}},
    {"long-comment", "[run]\n;@seed = 3\n[particles]\ncount = 5\n", 250, ' ', 2,
     {"line longer than 198 characters (it has 259)"}},
    /* a name that does not fit was cut short */
    {"long-name", "[run]\nname = @\n[particles]\ncount = 5\n", 150, 'n', 2, {"[run] name: longer than 127 characters"}},
};
#define NFILES (sizeof files / sizeof files[0])

static void run_bad_file(const bad_file *f)
{
    char path[4096], where[4200], need[3][512];
    int nneed = 0;
    for (; nneed < 3 && f->need[nneed]; nneed++)
        snprintf(need[nneed], sizeof need[nneed], "%s", f->need[nneed]);
    if (f->text) {
        snprintf(path, sizeof path, "%s/%s.ini", base, f->name);
        size_t n = strlen(f->text);
        char *text = malloc(n + (size_t)f->pad + 1), *w = text;
        for (const char *r = f->text; *r; r++) {
            if (*r == '@') {
                memset(w, f->padc, (size_t)f->pad);
                w += f->pad;
            } else {
                *w++ = *r;
            }
        }
        *w = '\0';
        tg_write_file(path, text, strlen(text));
        free(text);
    } else {
        snprintf(path, sizeof path, "%s/%s.d", base, f->name);
        mkdir(path, 0777);
    }
    if (f->line)
        snprintf(where, sizeof where, "tangle: %s:%d: ", path, f->line);
    else
        snprintf(where, sizeof where, "tangle: %s: ", path);
    expect_refused(f->name, path, where, nneed, need, f->text ? "whole file" : "a folder");
}

/* Bad values given with --set are blamed on --set, with key and range; a
 * key may be given once with --set (it still wins over the file's line). */
typedef struct {
    const char *name;
    const char *sets[2];
    const char *need[2];
} bad_set_case;

static const bad_set_case set_cases[] = {
    {"set-range", {"material.restitution=2"}, {"--set: [material] restitution = 2", "(0, 1]"}},
    /* it was blamed on the line of the file's last section header */
    {"set-section", {"fil.mode=top"}, {"tangle: --set: unknown section [fil]; did you mean [fill]?"}},
    {"set-twice", {"time.dt=5e-5", "time.dt=1e-5"}, {"tangle: --set: [time] dt given twice"}},
    {"set-no-section", {".dt=1e-5"}, {"tangle: --set: '.dt=1e-5': expected section.key=value"}},
    {"set-no-key", {"time.=1e-5"}, {"tangle: --set: 'time.=1e-5': expected section.key=value"}},
};
#define NSETS (sizeof set_cases / sizeof set_cases[0])

static void bad_set(const bad_set_case *b)
{
    char path[4096], out[4096], errp[4096], what[1024];
    snprintf(path, sizeof path, "%s/default.ini", base);
    tg_write_file(path, tg_case_default_text(), strlen(tg_case_default_text()));
    snprintf(out, sizeof out, "%s/out-%s", base, b->name);
    snprintf(errp, sizeof errp, "%s/%s.stderr", base, b->name);
    tg_args a = {0};
    tg_args_run(&a, path, out, b->sets[1] ? 2 : 1, b->sets);
    int rc = run_limited(&a, NULL, errp, 30.0);
    tg_args_free(&a);
    char *msg = tg_read_file(errp, NULL);
    printf("     --set %s%s%s: %s", b->sets[0], b->sets[1] ? " --set " : "", b->sets[1] ? b->sets[1] : "",
           msg ? msg : "(no stderr)\n");
    snprintf(what, sizeof what, "%s: exit status", b->name);
    CHECK_ABS(what, rc, 2, 0);
    for (int k = 0; k < 2 && b->need[k]; k++) {
        snprintf(what, sizeof what, "%s: message says '%s'", b->name, b->need[k]);
        CHECK(what, msg && strstr(msg, b->need[k]));
    }
    snprintf(what, sizeof what, "%s: output folder not created", b->name);
    CHECK(what, !tg_exists(out));
    free(msg);
}

/* In this process: the longest line read whole (198 characters), a UTF-8
 * byte order mark (its first [section] still counts for line numbers) and
 * \r\n line ends. */
static void line_ends(void)
{
    char path[4096], what[512];
    struct {
        const char *name, *text;
        int pad, ok, line;
    } t[] = {
        {"198 characters", "[run]\n;@\n[particles]\ncount = 5\n", 197, 1, 0},
        {"199 characters", "[run]\n;@\n[particles]\ncount = 5\n", 198, 0, 2},
        {"byte order mark", "\xEF\xBB\xBF[vessel]\noutlet_diameter = 5\n[particles]\ncount = 5\n", 0, 0, 2},
        {"\\r\\n line ends", "[run]\r\nname = crlf\r\n[time]\r\ndt = 1\r\n[particles]\r\ncount = 5\r\n", 0, 0, 4},
    };
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
        char text[1024], *w = text;
        for (const char *r = t[k].text; *r; r++) {
            if (*r == '@') {
                memset(w, 'x', (size_t)t[k].pad);
                w += t[k].pad;
            } else {
                *w++ = *r;
            }
        }
        *w = '\0';
        snprintf(path, sizeof path, "%s/line-ends-%zu.ini", base, k);
        tg_write_file(path, text, strlen(text));
        tg_case c;
        tg_error err = {0};
        tg_status st = tg_case_load(path, 0, NULL, &c, &err);
        printf("     %s: status %d%s%s\n", t[k].name, (int)st, st ? ": " : "", st ? err.msg : "");
        char where[4200];
        snprintf(where, sizeof where, "%s:%d: ", path, t[k].line);
        if (t[k].ok)
            snprintf(what, sizeof what, "%s: accepted", t[k].name);
        else
            snprintf(what, sizeof what, "%s: refused naming line %d", t[k].name, t[k].line);
        CHECK(what, t[k].ok ? st == TG_OK : (st == TG_EINPUT && !strncmp(err.msg, where, strlen(where))));
    }
}

/* An indented key line (common in hand-written INI files) after another
 * key. inih's multi-line values would glue it to the key above; the case
 * loader must read it as its own key, or refuse it naming its own line. */
static void indented_key(void)
{
    int line;
    /* the tests' own case, whose [material] has restitution = 0.97 just
     * above friction */
    char *text = edit(tg_test_case_text(), "material", "friction", "    friction = 0.25", &line);
    char path[4096], where[4200];
    snprintf(path, sizeof path, "%s/indented-key.ini", base);
    tg_write_file(path, text, strlen(text));
    free(text);
    snprintf(where, sizeof where, "%s:%d:", path, line);
    tg_case c;
    tg_error err = {0};
    tg_status st = tg_case_load(path, 0, NULL, &c, &err);
    printf("     indented key (line %d): status %d%s%s\n", line, (int)st, st ? ": " : "", st ? err.msg : "");
    int ok = (st == TG_OK && c.particle.mu == 0.25 && c.particle.e == 0.97) ||
             (st == TG_EINPUT && strstr(err.msg, where) && strstr(err.msg, "friction"));
    CHECK("indented key line: read as its own key (friction = 0.25, restitution kept), or refused naming its line", ok);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && !strcmp(s + a - b, suffix);
}

static void check_all(const char *dir, int *n, int *bad)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(p, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode)) {
            check_all(p, n, bad);
            continue;
        }
        if (!ends_with(e->d_name, ".ini"))
            continue;
        char outp[4096], errp[4096];
        snprintf(outp, sizeof outp, "%s/check.stdout", base);
        snprintf(errp, sizeof errp, "%s/check.stderr", base);
        tg_args a = {0};
        tg_args_add(&a, tg_tangle_bin());
        tg_args_add(&a, "run");
        tg_args_add(&a, p);
        tg_args_add(&a, "--check");
        int rc = run_limited(&a, outp, errp, 30.0);
        tg_args_free(&a);
        (*n)++;
        if (rc != 0 || !tg_file_contains(outp, ": ok")) {
            (*bad)++;
            printf("     --check refused %s (status %d):\n", p, rc);
            tg_print_file("       ", errp);
        }
    }
    closedir(d);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0); /* the log survives a crash */
    if (tg_make_tmpdir("tg_badinput", base, sizeof base)) {
        perror("mkdtemp");
        return 1;
    }
    printf("working in %s, program %s\n", base, tg_tangle_bin());
    write_sphere_files();
    if (default_numbers())
        return check_done();
    for (size_t k = 0; k < NCASES; k++)
        run_bad(&cases[k]);
    for (size_t k = 0; k < NFILES; k++)
        run_bad_file(&files[k]);
    for (size_t k = 0; k < NSETS; k++)
        bad_set(&set_cases[k]);
    line_ends();
    indented_key();

    const char *src = getenv("TG_SOURCE_DIR");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/cases", src && src[0] ? src : "..");
    int n = 0, bad = 0;
    check_all(dir, &n, &bad);
    printf("     %d case files under %s\n", n, dir);
    CHECK("--check: there are case files under cases/", n >= 1);
    char what[256];
    snprintf(what, sizeof what, "--check accepts every case under cases/ (%d of %d refused)", bad, n);
    CHECK(what, bad == 0);

    return tg_leave_workdir(base, check_done());
}
