/* Checkpoints of the earlier format still resume exactly (docs/restart.md).
 *
 * Format 3 keeps wall-contact slots only for the spheres near a wall
 * (sph.near, near.wkey, near.wxi); format 2 kept four for every sphere
 * (sph.wkey, sph.wxi). The tests' own case (spawn_util.h) is run through
 * the library to t = 0.45 s (filling: hundreds of wall contacts with
 * springs), a format-3 checkpoint is written, and this program turns it into
 * a format-2 file by hand, independently of checkpoint.c: every sphere gets
 * its slots from the near list (or empty ones: key -1, spring 0), the
 * near-wall fields are dropped, the version is set to 2 and the length and
 * checksum are made again. (The file is of version 5, whose pair list is in
 * two parts; the twin keeps the part apart, apart.* and late.*, which the
 * reader takes where it is present: this test is of the wall slots, and
 * tests/test_split.c is of a list whole, as before version 4.) Both files
 * are loaded and stepped 4,000 steps:
 * (1) the format-2 file loads; (2) it has the same near list and the same
 *     wall springs right after loading as the format-3 one (some non-zero);
 * (3) the two runs end with equal state hashes (tg_sim_state_hash), i.e.
 *     the old file resumes bit for bit like the new one.
 * (4) The profile of a resumed run (tangle resume --profile) covers this
 *     process only: its timers start at zero on loading, so its wall time,
 *     steps and sphere-steps must too. After 200 steps of the run resumed
 *     at t = 0.45 s it reports exactly 200 steps, at most the wall time
 *     measured around them (to its printed millisecond), and timers that
 *     add up to no more than that
 *     (the run's checkpointed wall time was once counted in and the
 *     "protocol and the rest" line held the whole run before the resume).
 */
#include "check.h"
#include "run_util.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    char name[72];
    const unsigned char *data;
    uint64_t len;
} fld;

/* The fields of a checkpoint image (magic 8, version 5, 0 4, payload 8,
 * fields, checksum 8); returns their number or -1. */
static int parse(const unsigned char *img, size_t n, fld *f, int max)
{
    uint64_t payload;
    if (n < 32)
        return -1;
    memcpy(&payload, img + 16, 8);
    if (24 + payload + 8 != n)
        return -1;
    int k = 0;
    for (uint64_t off = 24; off < 24 + payload && k < max; k++) {
        uint32_t nl;
        memcpy(&nl, img + off, 4);
        memcpy(&f[k].len, img + off + 4, 8);
        if (nl >= sizeof f[k].name)
            return -1;
        memcpy(f[k].name, img + off + 12, nl);
        f[k].name[nl] = 0;
        f[k].data = img + off + 12 + nl;
        off += 12 + nl + f[k].len;
    }
    return k;
}

static const fld *get(const fld *f, int n, const char *name)
{
    for (int k = 0; k < n; k++)
        if (!strcmp(f[k].name, name))
            return &f[k];
    return NULL;
}

/* Appends one field to the image at *at. */
static void put(unsigned char *img, size_t *at, const char *name, const void *data, uint64_t len)
{
    uint32_t nl = (uint32_t)strlen(name);
    memcpy(img + *at, &nl, 4);
    memcpy(img + *at + 4, &len, 8);
    memcpy(img + *at + 12, name, nl);
    memcpy(img + *at + 12 + nl, data, len);
    *at += 12 + nl + len;
}

/* Writes the format-2 twin of the format-3 file `in`; 0 on success. */
static int to_format2(const char *in, const char *out, int ns)
{
    size_t n;
    unsigned char *img = (unsigned char *)tg_read_file(in, &n);
    fld f[80];
    int nf = img ? parse(img, n, f, 80) : -1;
    const fld *fn = get(f, nf, "sph.near"), *fk = get(f, nf, "near.wkey"),
              *fx = get(f, nf, "near.wxi");
    if (nf < 0 || !fn || !fk || !fx || fn->len != (uint64_t)ns * 4) {
        free(img);
        return -1;
    }
    const int slots = 4; /* TG_WALL_SLOTS in both formats */
    int32_t *key = malloc((size_t)ns * slots * sizeof *key);
    double *xi = calloc((size_t)ns * slots * 3, sizeof *xi);
    for (int s = 0; s < ns; s++) {
        int32_t q;
        memcpy(&q, fn->data + 4 * (size_t)s, 4);
        for (int k = 0; k < slots; k++) {
            key[s * slots + k] = -1;
            if (q >= 0) {
                memcpy(&key[s * slots + k], fk->data + 4 * ((size_t)q * slots + k), 4);
                memcpy(&xi[3 * (s * slots + k)], fx->data + 24 * ((size_t)q * slots + k), 24);
            }
        }
    }
    uint64_t payload = 0;
    uint32_t ver = 2, zero = 0;
    for (int k = 0; k < nf; k++) {
        if (!strncmp(f[k].name, "near.", 5) || !strcmp(f[k].name, "sph.near"))
            continue;
        payload += 12 + strlen(f[k].name) + f[k].len;
        if (!strcmp(f[k].name, "sph.z0")) /* where format 2 had the slots */
            payload += 12 + 8 + (uint64_t)ns * slots * 4 + 12 + 7 + (uint64_t)ns * slots * 24;
    }
    size_t total = 24 + payload + 8, at = 24;
    unsigned char *o = malloc(total);
    memcpy(o, img, 8);
    memcpy(o + 8, &ver, 4);
    memcpy(o + 12, &zero, 4);
    memcpy(o + 16, &payload, 8);
    for (int k = 0; k < nf; k++) {
        if (!strncmp(f[k].name, "near.", 5) || !strcmp(f[k].name, "sph.near"))
            continue;
        put(o, &at, f[k].name, f[k].data, f[k].len);
        if (!strcmp(f[k].name, "sph.z0")) {
            put(o, &at, "sph.wkey", key, (uint64_t)ns * slots * 4);
            put(o, &at, "sph.wxi", xi, (uint64_t)ns * slots * 24);
        }
    }
    uint64_t h = tg_fnv1a(o, at); /* the checksum of everything before it */
    memcpy(o + at, &h, 8);
    int bad = at + 8 != total || tg_write_file(out, (const char *)o, total) != 0;
    free(o);
    free(key);
    free(xi);
    free(img);
    return bad ? -1 : 0;
}

int main(void)
{
    char dir[1024], p3[1200], p2[1200];
    tg_run *run = tg_test_run_to("tangle_ckpt_format", 0.45, dir, sizeof dir);
    if (!run)
        return 1;
    snprintf(p3, sizeof p3, "%s/v3.ckpt", dir);
    snprintf(p2, sizeof p2, "%s/v2.ckpt", dir);
    tg_error err = {0};
    if (tg_checkpoint_write(run, p3, &err) != TG_OK) {
        printf("FAIL making the checkpoint: %s\n", err.msg);
        return 1;
    }
    int ns = run->sim->s.n;
    tg_run_free(run);
    CHECK_ABS("the file written as version 5", tg_checkpoint_version(p3), 5, 0);
    CHECK("format 2 twin written by hand", to_format2(p3, p2, ns) == 0);
    CHECK_ABS("format 2 twin has version 2", tg_checkpoint_version(p2), 2, 0);

    tg_run *a = NULL, *b = NULL;
    tg_status sa = tg_run_load(p3, NULL, &a, &err);
    tg_status sb = tg_run_load(p2, NULL, &b, &err);
    CHECK("(1) format 3 file loads", sa == TG_OK);
    CHECK("(1) format 2 file loads", sb == TG_OK);
    if (sa != TG_OK || sb != TG_OK) {
        printf("     %s\n", err.msg);
        return tg_check_failures;
    }
    const tg_spheres *A = &a->sim->s, *B = &b->sim->s;
    int springs = 0, same = A->nnear == B->nnear;
    for (int q = 0; same && q < A->nnear; q++) {
        same &= A->nlist[q] == B->nlist[q];
        for (int k = 0; k < TG_WALL_SLOTS; k++) {
            size_t e = (size_t)q * TG_WALL_SLOTS + k;
            same &= A->wkey[e] == B->wkey[e] && !memcmp(A->wxi + 3 * e, B->wxi + 3 * e, 24);
            springs += A->wkey[e] >= 0 && (A->wxi[3 * e] != 0.0 || A->wxi[3 * e + 1] != 0.0);
        }
    }
    printf("     %d spheres, %d near a wall, %d wall contacts with a spring\n", ns, A->nnear, springs);
    CHECK("(2) wall springs to carry over (the test has something to test)", springs > 10);
    CHECK("(2) same near-wall list and wall slots after loading, bit for bit", same);
    tg_error e1 = {0}, e2 = {0};
    tg_status s1 = tg_sim_step(a->sim, 4000, &e1), s2 = tg_sim_step(b->sim, 4000, &e2);
    CHECK("(3) both step", s1 == TG_OK && s2 == TG_OK);
    uint64_t ha = tg_sim_state_hash(a->sim), hb = tg_sim_state_hash(b->sim);
    printf("     after 4000 steps: hash %016llx (format 3) %016llx (format 2), %ld rebuilds\n",
           (unsigned long long)ha, (unsigned long long)hb, a->sim->rebuilds);
    CHECK("(3) the format-2 file resumes bit for bit like the format-3 one", ha == hb);
    tg_run_free(a);
    tg_run_free(b);

    tg_run *r = NULL;
    if (tg_run_load(p3, NULL, &r, &err) != TG_OK) {
        printf("FAIL (4) reloading: %s\n", err.msg);
        return tg_check_failures + 1;
    }
    const double w0 = tg_now();
    tg_status s4 = tg_run_execute(r, r->sim->t + 200 * r->c.dt, &err);
    const double elapsed = tg_now() - w0;
    char *text = NULL;
    size_t len = 0;
    FILE *mf = open_memstream(&text, &len);
    tg_run_print_profile(r, mf);
    fclose(mf);
    double wall = -1.0, pct = 0.0, v;
    long steps = -1;
    char name[64];
    const char *line = text;
    sscanf(line, "profile: %lf s wall, %ld steps", &wall, &steps);
    /* the timer lines: "  name words   seconds s   percent %" */
    while ((line = strchr(line, '\n')) && *++line)
        if (sscanf(line, " %63[a-z (),+-] %lf s %lf %%", name, &v, &v) == 3 && !strstr(name, "rest"))
            pct += v;
    printf("     resumed: %s", text);
    CHECK("(4) the resumed run steps", s4 == TG_OK);
    CHECK_ABS("(4) profile steps: this process's", (double)steps, 200.0, 0.0);
    printf("     profile wall %.6f s, measured %.6f s\n", wall, elapsed);
    /* printed to the millisecond: within half of one of the measured time */
    CHECK("(4) profile wall time within the time measured around the steps",
          wall > 0.0 && wall <= elapsed + 0.0005);
    CHECK("(4) the timers take at most the profile's wall time", pct <= 100.0 + 0.05 * 6);
    free(text);
    tg_run_free(r);
    printf("%d checks, %d failed\n", tg_check_count, tg_check_failures);
    return tg_leave_workdir(dir, tg_check_failures);
}
