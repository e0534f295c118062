/* The command line typed wrong, as a user would: a missing value after an
 * option, an unknown option, an option given twice, a value that is not a
 * number, a picture in a folder that does not exist, a run folder without
 * the file a command reads, more arguments than a command takes. Each
 * must stop with exit status 2 and one line on stderr that says what is
 * wrong (the texts below), and write nothing: the work folder, which holds
 * a finished run of a tiny case with snapshots, the case and an empty
 * folder, is the same afterwards (names, sizes, mtimes, content hashes), and
 * the folder a run would write by default (out/NAME) is not created. A
 * bare command (no arguments) prints its usage, also with status 2.
 */
#include "check.h"
#include "spawn_util.h"

static char base[2048], work[2100];

#define NAME "tg_test_cli"
static const char *tiny_case =
    "; written by tests/test_cli.c\n"
    "[run]\nname = " NAME "\nend_time = 0.05\nsnapshot_interval = 0.02\nthreads = 1\n"
    "[vessel]\ndiameter = 0.4\nheight = 1.2\noutlet_diameter = 0.36\n"
    "[particles]\ncount = 5\n";

typedef struct {
    const char *args[12]; /* after the program; {W} is the work folder */
    const char *need;     /* the message must hold this */
    int usage;            /* the usage text, several lines */
} bad_cli;

/* {W}/case.ini: the tiny case; {W}/run: its finished run; {W}/empty: an
 * empty folder; {W}/p.png: a picture that must not appear. */
static const bad_cli cases[] = {
    {{"run", "{W}/case.ini", "-o"}, "tangle run: -o needs the output folder after it", 0},
    {{"run", "{W}/case.ini", "-o", "--check"}, "tangle run: -o needs the output folder after it", 0},
    {{"run", "{W}/case.ini", "--set"}, "tangle run: --set needs section.key=value after it", 0},
    {{"run", "{W}/case.ini", "--set", "foo"}, "tangle: --set: 'foo': expected section.key=value", 0},
    {{"run", "{W}/case.ini", "--bogus"}, "tangle run: unknown option --bogus", 0},
    {{"run", "{W}/case.ini", "-o", "{W}/a", "-o", "{W}/b"}, "tangle run: -o given twice ({W}/a, then {W}/b)", 0},
    {{"run", "{W}/case.ini", "{W}/case.ini"}, "tangle run: one case at a time", 0},
    {{"run", "-o", "{W}/a"}, "tangle run: no case file given", 0},
    {{"run"}, "usage: tangle run CASE.ini", 1},
    {{"resume", "{W}/run", "--threads"}, "tangle resume: --threads needs a thread count after it", 0},
    {{"resume", "{W}/run", "--threads", "-1"}, "tangle: --threads expects a whole number in [0, 1024], got '-1'", 0},
    {{"resume", "{W}/run", "--threads", "2", "--threads", "3"}, "tangle resume: --threads given twice (2, then 3)", 0},
    {{"resume", "{W}/run", "--bogus"}, "tangle resume: unknown option --bogus", 0},
    {{"resume", "{W}/run", "{W}/empty"}, "tangle resume: one run folder at a time", 0},
    {{"resume", "{W}/empty"}, "tangle: cannot open checkpoint {W}/empty/checkpoint.bin", 0},
    {{"resume"}, "usage: tangle resume RUN_DIR", 1},
    {{"plot", "{W}/empty", "-o", "{W}/p.png"}, "tangle: {W}/empty: cannot read {W}/empty/timeseries.csv", 0},
    {{"plot", "{W}/run", "-o", "{W}/nodir/p.png"}, "tangle plot: cannot write {W}/nodir/p.png: there is no folder {W}/nodir", 0},
    {{"plot", "{W}/run", "-o", "{W}/run"}, "tangle plot: {W}/run is a folder; give a file name", 0},
    {{"plot", "{W}/run"}, "tangle plot: no picture to write; give -o FILE.png or FILE.svg", 0},
    {{"plot", "-o", "{W}/p.png"}, "tangle plot: no run folder given", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "-o", "{W}/q.png"}, "tangle plot: -o given twice", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "--label", "a", "--label", "b"}, "tangle plot: 2 labels for 1 run", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "--window", "-1"}, "tangle plot: --window must be >= 0 s, got -1", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "--window", "nan"}, "tangle: --window expects a number, got 'nan'", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "--size", "100"}, "tangle plot: --size expects WxH in pixels, got '100'", 0},
    {{"plot", "{W}/run", "-o", "{W}/p.png", "--title"}, "tangle plot: --title needs a title after it", 0},
    {{"plot"}, "usage: tangle plot RUN_DIR...", 1},
    {{"render", "{W}/run", "-o", "{W}/p.png"}, "tangle render: no moment given; give --time T or --since-open T", 0},
    {{"render", "{W}/run", "--time", "0"}, "tangle render: no picture to write", 0},
    {{"render", "{W}/run", "--time"}, "tangle render: --time needs a time in seconds after it", 0},
    {{"render", "{W}/run", "--time", "abc", "-o", "{W}/p.png"}, "tangle: --time expects a number, got 'abc'", 0},
    {{"render", "{W}/run", "--time", "1e400", "-o", "{W}/p.png"}, "tangle: --time expects a number, got '1e400'", 0},
    {{"render", "{W}/run", "--time", "0", "--since-open", "1", "-o", "{W}/p.png", 0},
     "tangle render: give one moment: --time or --since-open, once", 0},
    {{"render", "{W}/run", "--time", "0", "-o", "{W}/p.png", "--height", "12.7", 0},
     "tangle: --height expects a whole number in [64, 20000], got '12.7'", 0},
    {{"render", "{W}/run", "--time", "0", "-o", "{W}/p.png", "--zmax", "-1", 0},
     "tangle render: --zmax must be > 0 m (above the outlet plane), got -1", 0},
    {{"render", "{W}/run", "--time", "0", "-o", "{W}/nodir/p.png"}, "tangle render: cannot write {W}/nodir/p.png", 0},
    {{"render", "{W}/run", "--time", "0", "-o", "{W}/p.png", "--frame", "3"}, "tangle render: unknown option --frame", 0},
    {{"render", "{W}/run", "{W}/empty", "--time", "0", "-o", "{W}/p.png"}, "tangle render: one run folder at a time", 0},
    {{"render", "{W}/empty", "--time", "0", "-o", "{W}/p.png"}, "tangle: {W}/empty: cannot read {W}/empty/snapshots.pvd", 0},
    {{"render"}, "usage: tangle render RUN_DIR", 1},
    {{"shape", "u(2:6,90)", "--radius"}, "tangle shape: --radius needs a radius in m after it", 0},
    {{"shape", "u(2:6,90)", "-x"}, "tangle shape: unknown option -x", 0},
    {{"shape", "u(2:6,90)", "--png", "{W}/nodir/p.png"}, "tangle shape: cannot write {W}/nodir/p.png: there is no folder", 0},
    {{"shape", "u(2:6,90)", "--png", "{W}/p.png", "--size", "12.5", 0},
     "tangle: --size expects a whole number in [64, 8000], got '12.5'", 0},
    {{"keys", "extra"}, "tangle keys: takes no arguments (got extra)", 0},
    {{"runn", "{W}/case.ini"}, "tangle: unknown command 'runn'", 1},
};
#define NCASES (sizeof cases / sizeof cases[0])

/* in with every {W} replaced by the work folder */
static void subst(char *out, size_t n, const char *in)
{
    size_t o = 0;
    while (*in && o + 1 < n) {
        if (!strncmp(in, "{W}", 3)) {
            o += (size_t)snprintf(out + o, n - o, "%s", work);
            if (o >= n) o = n - 1;
            in += 3;
        } else {
            out[o++] = *in++;
        }
    }
    out[o] = '\0';
}

static void run_case(const bad_cli *b, const char *default_out)
{
    char errp[4096], arg[4400], need[4400], what[5000], shown[4400] = "tangle";
    tg_args a = {0};
    tg_args_add(&a, tg_tangle_bin());
    for (int k = 0; k < 12 && b->args[k]; k++) {
        subst(arg, sizeof arg, b->args[k]);
        tg_args_add(&a, arg);
        size_t n = strlen(shown);
        snprintf(shown + n, sizeof shown - n, " %s", b->args[k]);
    }
    subst(need, sizeof need, b->need);
    snprintf(errp, sizeof errp, "%s/cli.stderr", base);
    tg_dirstate before, after, dbefore, dafter;
    tg_dirstate_take(&before, work);
    tg_dirstate_take(&dbefore, default_out);
    int rc = tg_run_cmd(&a, NULL, errp);
    tg_args_free(&a);
    tg_dirstate_take(&after, work);
    tg_dirstate_take(&dafter, default_out);
    char *msg = tg_read_file(errp, NULL);
    if (!msg)
        msg = strdup("");
    printf("     %s: %s", shown, b->usage ? "(usage)\n" : (msg[0] ? msg : "(no stderr)\n"));
    snprintf(what, sizeof what, "%s: exit status", shown);
    CHECK_ABS(what, rc, 2, 0);
    snprintf(what, sizeof what, "%s: message says '%s'", shown, b->need);
    CHECK(what, strstr(msg, need) != NULL);
    if (!b->usage) {
        int lines = 0;
        for (const char *p = msg; *p; p++)
            lines += *p == '\n';
        snprintf(what, sizeof what, "%s: one line (got %d)", shown, lines);
        CHECK(what, lines == 1);
    }
    snprintf(what, sizeof what, "%s: nothing written in the work folder", shown);
    CHECK(what, tg_dirstate_same(&before, &after));
    snprintf(what, sizeof what, "%s: %s not written", shown, default_out);
    CHECK(what, tg_dirstate_same(&dbefore, &dafter));
    free(msg);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (tg_make_tmpdir("tg_cli", base, sizeof base)) {
        perror("mkdtemp");
        return 1;
    }
    printf("working in %s, program %s\n", base, tg_tangle_bin());
    char p[4096], q[4096];
    snprintf(work, sizeof work, "%s/w", base);
    mkdir(work, 0777);
    snprintf(p, sizeof p, "%s/case.ini", work);
    tg_write_file(p, tiny_case, strlen(tiny_case));
    snprintf(q, sizeof q, "%s/empty", work);
    mkdir(q, 0777);
    snprintf(q, sizeof q, "%s/run", work);
    tg_args a = {0};
    tg_args_run(&a, p, q, 0, NULL);
    int rc = tg_run_cmd(&a, NULL, NULL);
    tg_args_free(&a);
    CHECK_ABS("the run to test against: exit status", rc, 0, 0);
    if (rc)
        return tg_leave_workdir(base, check_done());
    /* tests run in the build folder: a run without -o would write here */
    const char *default_out = "out/" NAME;
    for (size_t k = 0; k < NCASES; k++)
        run_case(&cases[k], default_out);
    return tg_leave_workdir(base, check_done());
}
