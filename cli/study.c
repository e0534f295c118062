/* study.c: reading a study file (docs/study-files.md) with libinih. */
#include "study.h"
#include <ctype.h>
#include <ini.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    study *s;
    int cur;          /* the run being read, -1 in [study] or [all] */
    int section;      /* 0 study, 1 all, 2 a run */
    int *lines;       /* the line of each key = value, in file order */
    int nlines, at;
    int failed;
} reader;

static void trim(char *t)
{
    char *p = t;
    while (isspace((unsigned char)*p)) p++;
    memmove(t, p, strlen(p) + 1);
    size_t n = strlen(t);
    while (n && isspace((unsigned char)t[n - 1])) t[--n] = '\0';
}

/* The lines of the file's "key = value" entries, in order (inih reports
 * no line numbers). */
static int scan(const char *path, int **out)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    int cap = 64, n = 0, line = 0;
    int *l = malloc((size_t)cap * sizeof *l);
    char buf[4096];
    while (l && fgets(buf, sizeof buf, f)) {
        line++;
        trim(buf);
        if (!buf[0] || buf[0] == ';' || buf[0] == '#' || buf[0] == '[' || !strpbrk(buf, "=:"))
            continue;
        if (n == cap) {
            int *nl = realloc(l, (size_t)(cap *= 2) * sizeof *l);
            if (!nl) { free(l); l = NULL; break; }
            l = nl;
        }
        l[n++] = line;
    }
    fclose(f);
    *out = l;
    return l ? n : -1;
}

static int fail(reader *r, int line, const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "tangle: %s:%d: ", r->s->path, line);
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, "\n");
    r->failed = 1;
    return 0;
}

static int parse_seeds(study_run *run, const char *v)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", v);
    run->nseeds = 0;
    for (char *t = strtok(buf, ", "); t; t = strtok(NULL, ", ")) {
        char *end;
        long x = strtol(t, &end, 10);
        if (*end || x < 0 || x > 4294967295L || run->nseeds == STUDY_MAX_SEEDS)
            return -1;
        run->seed[run->nseeds++] = x;
    }
    return run->nseeds ? 0 : -1;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    study *s = r->s;
    int line = r->at < r->nlines ? r->lines[r->at] : 0;
    r->at++;
    if (r->failed)
        return 0;
    char v[1024];
    snprintf(v, sizeof v, "%s", value ? value : "");
    trim(v);
    if (!strcmp(section, "study")) {
        if (!strcmp(name, "name")) snprintf(s->name, sizeof s->name, "%s", v);
        else if (!strcmp(name, "runs")) snprintf(s->runs_dir, sizeof s->runs_dir, "%s", v);
        else if (!strcmp(name, "results")) snprintf(s->results_dir, sizeof s->results_dir, "%s", v);
        else if (!strcmp(name, "window_start")) {
            char *end;
            double w = strtod(v, &end);
            if (*end || !v[0] || !(w >= 0.0 && w < 1e6))
                return fail(r, line, "[study] window_start = %s: must be a number of seconds in [0, 1e6)%s", v, "");
            s->window_start = w;
        } else if (!strcmp(name, "threads")) {
            char *end;
            long t = strtol(v, &end, 10);
            if (*end || !v[0] || t < 0 || t > 1024)
                return fail(r, line, "[study] threads = %s: must be a whole number in [0, 1024]%s", v, "");
            s->threads = (int)t;
        } else
            return fail(r, line, "[study] unknown key '%s' (name, runs, results, threads, window_start)%s", name, "");
        return 1;
    }
    /* [all] and the runs: section.key overrides; a run also has case, seeds */
    study_run *run = NULL;
    if (strcmp(section, "all")) {
        if (s->nruns == 0 || strcmp(s->run[s->nruns - 1].name, section)) {
            for (int k = 0; k < s->nruns; k++)
                if (!strcmp(s->run[k].name, section))
                    return fail(r, line, "[%s] opened again: each run is one section%s", section, "");
            if (s->nruns == STUDY_MAX_RUNS)
                return fail(r, line, "[%s]: more than the %s runs a study may have", section, "256");
            run = &s->run[s->nruns++];
            memset(run, 0, sizeof *run);
            snprintf(run->name, sizeof run->name, "%s", section);
            run->line = line;
            run->nseeds = 1;
            run->seed[0] = -1; /* the case's own */
        }
        run = &s->run[s->nruns - 1];
        if (!strcmp(name, "case")) {
            snprintf(run->case_path, sizeof run->case_path, "%s", v);
            return 1;
        }
        if (!strcmp(name, "seeds")) {
            if (parse_seeds(run, v))
                return fail(r, line, "[%s] seeds = %s: a list of whole numbers in [0, 4294967295], "
                                     "at most 32", section, v);
            return 1;
        }
    }
    if (!strchr(name, '.'))
        return fail(r, line, "[%s] unknown key '%s' (case, seeds, or section.key = value to override)",
                    section, name);
    char (*set)[512] = run ? run->set : s->set;
    int *n = run ? &run->nsets : &s->nsets;
    if (*n == STUDY_MAX_SETS)
        return fail(r, line, "[%s] more than 64 overrides%s", section, "");
    snprintf(set[(*n)++], sizeof set[0], "%s=%s", name, v);
    return 1;
}

int study_load(const char *path, study *s)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    s->threads = 1;
    s->window_start = 1.0;
    reader r = {s, -1, 0, NULL, 0, 0, 0};
    r.nlines = scan(path, &r.lines);
    if (r.nlines < 0) {
        fprintf(stderr, "tangle: cannot read study file %s\n", path);
        return -1;
    }
    int rc = ini_parse(path, handler, &r);
    free(r.lines);
    if (r.failed)
        return -1;
    if (rc != 0) {
        fprintf(stderr, "tangle: %s:%d: syntax error\n", path, rc);
        return -1;
    }
    if (!s->name[0]) {
        fprintf(stderr, "tangle: %s: [study] name is missing\n", path);
        return -1;
    }
    if (!s->runs_dir[0]) snprintf(s->runs_dir, sizeof s->runs_dir, "runs/%s", s->name);
    if (!s->results_dir[0]) snprintf(s->results_dir, sizeof s->results_dir, "study/%s", s->name);
    if (s->nruns == 0) {
        fprintf(stderr, "tangle: %s: no runs (a run is a section [NAME] with case = PATH)\n", path);
        return -1;
    }
    for (int k = 0; k < s->nruns; k++) {
        if (!s->run[k].case_path[0]) {
            fprintf(stderr, "tangle: %s:%d: [%s] has no case = PATH\n", path, s->run[k].line, s->run[k].name);
            return -1;
        }
        for (int j = 0; j < s->run[k].nseeds; j++) {
            tg_case c;
            char dir[2048];
            if (study_case(s, k, j, &c, dir, sizeof dir))
                return -1;
        }
    }
    return 0;
}

int study_case(const study *s, int r, int k, tg_case *c, char *dir, size_t dirlen)
{
    const study_run *run = &s->run[r];
    char *sets[2 * STUDY_MAX_SETS + 2];
    char seed[64], name[200];
    int n = 0;
    for (int i = 0; i < s->nsets; i++) sets[n++] = (char *)s->set[i];
    for (int i = 0; i < run->nsets; i++) sets[n++] = (char *)run->set[i];
    snprintf(name, sizeof name, "run.name=%s", run->name);
    sets[n++] = name;
    if (run->seed[k] >= 0) {
        snprintf(seed, sizeof seed, "run.seed=%ld", run->seed[k]);
        sets[n++] = seed;
    }
    tg_error err = {0};
    if (tg_case_load(run->case_path, n, sets, c, &err) != TG_OK) {
        fprintf(stderr, "tangle: %s:%d: [%s]: %s\n", s->path, run->line, run->name, err.msg);
        return -1;
    }
    snprintf(dir, dirlen, "%s/%s-s%ld", s->runs_dir, run->name, c->seed);
    return 0;
}
