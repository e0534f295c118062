/* pace.c: sharing a loop's work among threads by how fast each got through
 * its share before.
 *
 * The cores of a workstation need not run at one speed (this machine's two
 * vCPUs trade places from one minute to the next; hybrid processors have
 * fast and slow cores by design), and the parts of a bed do not cost the
 * same. A loop cut into equal contiguous shares then waits for its slowest
 * thread. Each such loop keeps a tg_pace: every thread's seconds per item in
 * a running mean, from which the next cuts are made. Where a loop is cut
 * changes nothing it computes (each caller's results are independent of
 * the cut: tests/test_determinism.c cuts at random with TG_CUTS_JITTER).
 */
#include "pace.h"
#include <stdint.h>

void tg_pace_note(tg_pace *p, int nt, int u, double seconds, long items)
{
    if (p->nt != nt) { /* measured anew for another team */
        for (int k = 0; k < TG_MAX_THREADS; k++)
            p->spi[k] = 0.0;
        p->nt = nt;
    }
    if (items <= 0 || !(seconds > 0.0))
        return;
    const double c = seconds / (double)items;
    /* a mean over some ten passes: one pass of a few milliseconds is easily
     * disturbed */
    p->spi[u] = p->spi[u] > 0.0 ? 0.9 * p->spi[u] + 0.1 * c : c;
}

void tg_pace_cut(int mode, long step, const tg_pace *p, int nt, int n, int minlen, int lastmin,
                 int32_t *cut)
{
    double w[TG_MAX_THREADS], all = 0.0;
    for (int u = 0; u < nt; u++) {
        if (mode == TG_CUTS_JITTER) { /* at random: a hash of the step and the share */
            uint64_t x = ((uint64_t)step + 1) * 0x9E3779B97F4A7C15ull ^ (uint64_t)(u + 1);
            x ^= x >> 31;
            x *= 0xBF58476D1CE4E5B9ull;
            w[u] = 0.25 + (double)(x >> 40 & 1023) / 256.0;
        } else {
            w[u] = mode == TG_CUTS_PACE && p->nt == nt && p->spi[u] > 0.0 ? 1.0 / p->spi[u] : 1.0;
        }
        all += w[u];
    }
    cut[0] = 0;
    double sofar = 0.0;
    for (int t = 1; t < nt; t++) {
        sofar += w[t - 1];
        const int c = (int)(n * (sofar / all) + 0.5);
        const int lo = cut[t - 1] + minlen, hi = n - (nt - 1 - t) * minlen - lastmin;
        cut[t] = c < lo ? lo : c > hi ? hi : c;
    }
    cut[nt] = n;
}
