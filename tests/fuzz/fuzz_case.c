/* fuzz_case.c: libFuzzer target for the case-file parser (tg_case_load).
 *
 * Each input is written to a private temporary file and loaded as a case
 * file; its first line (up to 200 bytes) is also tried as a --set override
 * on the embedded default case. The loader must return TG_OK, or TG_EINPUT
 * (or TG_ENOMEM) with a message; a case it accepts must satisfy the ranges
 * the key table promises. Anything else is a crash that libFuzzer keeps.
 * Built and run by `make fuzz` (tests/fuzz/fuzz.mk); crashers found go to
 * tests/fuzz/regressions/, which test_fuzz_regressions replays.
 */
#include "tangle.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void must(int cond, const char *what, const tg_case *c)
{
    if (!cond) {
        fprintf(stderr, "fuzz_case: accepted a case that breaks '%s' (%s)\n", what, c->path);
        abort();
    }
}

/* What validation promises about an accepted case. */
static void check_case(const tg_case *c)
{
    must(c->dt > 0 && isfinite(c->dt), "dt > 0", c);
    must(c->particle.e > 0 && c->particle.e <= 1, "restitution in (0, 1]", c);
    must(c->wall.e > 0 && c->wall.e <= 1, "wall restitution in (0, 1]", c);
    must(c->particle.nu > -1 && c->particle.nu < 0.5, "poisson_ratio in (-1, 0.5)", c);
    must(c->wall.nu > -1 && c->wall.nu < 0.5, "wall poisson_ratio in (-1, 0.5)", c);
    must(c->particle.E > 0 && c->particle.density > 0, "E, density > 0", c);
    must(c->outlet_diameter > 0 && c->outlet_diameter < c->bed_diameter, "outlet narrower than the bed", c);
    must(c->radius > 0, "radius > 0", c);
    must(c->count >= 1, "count >= 1", c);
    must(c->nshapes >= 1 && c->nshapes <= TG_MAX_SHAPES, "1..TG_MAX_SHAPES shapes", c);
    double sum = 0;
    for (int k = 0; k < c->nshapes; k++) {
        must(c->fraction[k] > 0 && c->fraction[k] <= 1, "fraction in (0, 1]", c);
        must(memchr(c->shape[k], '\0', sizeof c->shape[k]) != NULL, "shape spec terminated", c);
        sum += c->fraction[k];
    }
    must(fabs(sum - 1.0) <= 1e-6, "fractions add up to 1", c);
    must(memchr(c->name, '\0', sizeof c->name) != NULL, "name terminated", c);
    must(memchr(c->path, '\0', sizeof c->path) != NULL, "path terminated", c);
}

static void check_result(tg_status st, const tg_error *err, const tg_case *c)
{
    if (st == TG_OK) {
        check_case(c);
        return;
    }
    if (st != TG_EINPUT && st != TG_ENOMEM) {
        fprintf(stderr, "fuzz_case: tg_case_load returned %d\n", (int)st);
        abort();
    }
    if (!err->msg[0] || !memchr(err->msg, '\0', sizeof err->msg)) {
        fprintf(stderr, "fuzz_case: refused without a message\n");
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char path[128];
    if (!path[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(path, sizeof path, "%s/tg_fuzz_case_%d.ini", t && t[0] ? t : "/tmp", (int)getpid());
    }
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    if (size)
        fwrite(data, 1, size, f);
    fclose(f);

    tg_case c;
    tg_error err;
    memset(&err, 0, sizeof err);
    check_result(tg_case_load(path, 0, NULL, &c, &err), &err, &c);

    /* the first line as an override */
    char line[201];
    size_t n = 0;
    while (n < size && n < 200 && data[n] != '\n') {
        line[n] = (char)data[n];
        n++;
    }
    line[n] = '\0';
    if (n && strlen(line) == n) {
        char *ov[1] = {line};
        memset(&err, 0, sizeof err);
        check_result(tg_case_load(NULL, 1, ov, &c, &err), &err, &c);
    }
    return 0;
}
