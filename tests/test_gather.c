/* tangle gather's Beverloo fit (docs/study-files.md) on runs made up to
 * obey the law exactly: spheres of 60 mm (d_v = 0.06 m), bulk density
 * 0.6 x 1760 kg/m^3, C = 0.58, k = 1.5; six outlets, each run's steady
 * window holding exits one every 1/W seconds for rates W of 200 to 1000
 * clusters/s of 1 kg each, the outlets D = (W / (C rho_b sqrt g))^(2/5) + k d.
 * The fit must give C and k back to 1e-6, intervals that hold them, and
 * leave out an outlet that arched (naming it as the smallest that did).
 */
#include "check.h"
#include "spawn_util.h"
#include "tangle.h"
#include <stdlib.h>
#include <string.h>

#define C_TRUE 0.58
#define K_TRUE 1.5
#define PACK 0.6

static char base[1024];

/* A kept run of spheres at outlet D with exits one every dt from the
 * window's start (1 s) to its end. */
static int make_run(const char *name, double D, double dt, int n, int arched)
{
    char dir[1400], p[1600];
    snprintf(dir, sizeof dir, "%s/results/runs/%s-s1", base, name);
    if (tg_mkdir_p(dir))
        return -1;
    char set_d[64];
    snprintf(set_d, sizeof set_d, "vessel.outlet_diameter=%.17g", D);
    char *sets[] = {"particles.shapes=sphere", "particles.radius=0.03", "particles.count=5000",
                    "vessel.diameter=3", set_d};
    tg_case c;
    tg_error err = {0};
    if (tg_case_load(NULL, 5, sets, &c, &err) != TG_OK) {
        printf("FAIL case: %s\n", err.msg);
        return -1;
    }
    char *text = tg_case_to_text(&c);
    snprintf(p, sizeof p, "%s/case.ini", dir);
    int bad = !text || tg_write_file(p, text, strlen(text));
    free(text);
    char buf[4096];
    double t_end = 1.0 + n * dt;
    snprintf(buf, sizeof buf,
             "shapes sphere 1\noutlet_diameter_m %.17g\nsettled_clusters 100000\nsettled_packing_fraction %g\n"
             "discharged_clusters %d\ndischarged_mass_kg %d\ntime_after_opening_s %.6f\narched %s\n",
             D, PACK, n, n, t_end, arched ? "yes" : "no");
    snprintf(p, sizeof p, "%s/summary.txt", dir);
    bad |= tg_write_file(p, buf, strlen(buf));
    snprintf(buf, sizeof buf, "study bev\nrun %s\nseed 1\ncase x\ncase_hash 0\ncommit test\n", name);
    snprintf(p, sizeof p, "%s/study.txt", dir);
    bad |= tg_write_file(p, buf, strlen(buf));
    snprintf(p, sizeof p, "%s/clusters.csv", dir);
    FILE *f = fopen(p, "w");
    if (!f)
        return -1;
    fprintf(f, "id,shape,x_settled_m,y_settled_m,z_settled_m,layer,exit_time_s,entangled_settled\n");
    for (int j = 1; j <= n; j++)
        fprintf(f, "%d,\"sphere\",0,0,1,0,%.6f,0\n", j, 1.0 + j * dt);
    return fclose(f) || bad ? -1 : 0;
}

static double field(const char *line, int k)
{
    for (int i = 0; i < k && line; i++)
        line = strchr(line, ',') ? strchr(line, ',') + 1 : NULL;
    return line && *line != '-' ? atof(line) : NAN;
}

int main(void)
{
    if (tg_make_tmpdir("gather", base, sizeof base)) {
        printf("FAIL work folder\n");
        return 1;
    }
    const double rho_b = PACK * 1760.0, d = 0.06, sg = sqrt(9.81);
    /* rates whose spacing 1/W prints exactly with 6 decimals */
    const double W[6] = {1000, 800, 500, 400, 250, 200};
    char study[4096 * 2] = "", path[1200];
    int n = snprintf(study, sizeof study, "[study]\nname = bev\nruns = %s/runs\nresults = %s/results\n", base, base);
    for (int i = 0; i < 7; i++) {
        double w = i < 6 ? W[i] : 100.0;
        double D = pow(w / (C_TRUE * rho_b * sg), 0.4) + K_TRUE * d;
        char name[32];
        snprintf(name, sizeof name, "out%d", i);
        /* the seventh is the smallest outlet, and arched: left out of the fit */
        if (i == 6)
            D = 0.2;
        CHECK("made a run", make_run(name, D, 1.0 / w, (int)(2.0 * w), i == 6) == 0);
        n += snprintf(study + n, sizeof study - (size_t)n,
                      "\n[%s]\ncase = %s/results/runs/%s-s1/case.ini\n", name, base, name);
    }
    snprintf(path, sizeof path, "%s/bev.ini", base);
    tg_write_file(path, study, strlen(study));
    tg_args a = {0};
    tg_args_add(&a, tg_tangle_bin());
    tg_args_add(&a, "gather");
    tg_args_add(&a, path);
    CHECK("tangle gather: exit 0", tg_run_cmd(&a, NULL, NULL) == 0);
    tg_args_free(&a);
    snprintf(path, sizeof path, "%s/results/beverloo.csv", base);
    char *csv = tg_read_file(path, NULL);
    CHECK("beverloo.csv written", csv && strchr(csv, '\n'));
    const char *row = csv ? strchr(csv, '\n') + 1 : "";
    /* family,angle_deg,runs,outlets,d_v_m,rho_b,C,C_lo,C_hi,k,k_lo,k_hi,smallest_arched */
    CHECK("its row is the spheres'", !strncmp(row, "spheres,", 8));
    CHECK_ABS("runs in the fit (the arched one left out)", field(row, 2), 6, 0);
    CHECK_REL("d_v = 0.06 m", field(row, 4), d, 1e-9);
    CHECK_REL("rho_b = 0.6 x 1760", field(row, 5), rho_b, 1e-9);
    CHECK_REL("C fitted", field(row, 6), C_TRUE, 1e-6);
    CHECK_REL("k fitted", field(row, 9), K_TRUE, 1e-5);
    CHECK("C's interval holds it", field(row, 7) <= C_TRUE * (1 + 1e-6) && field(row, 8) >= C_TRUE * (1 - 1e-6));
    CHECK("k's interval holds it", field(row, 10) <= K_TRUE * (1 + 1e-5) && field(row, 11) >= K_TRUE * (1 - 1e-5));
    CHECK_REL("the smallest outlet that arched", field(row, 12), 0.2, 1e-12);
    if (csv)
        printf("     %s", row);
    free(csv);
    /* the sweep's figure, with the fit and the arched outlet, is drawn */
    snprintf(path, sizeof path, "%s/results/rate-vs-outlet.png", base);
    size_t len = 0;
    char *png = tg_read_file(path, &len);
    CHECK("rate-vs-outlet.png written", png && len > 1000 && !memcmp(png, "\x89PNG", 4));
    free(png);
    return tg_leave_workdir(base, check_done());
}
