# bench/median.awk: the median of the values v[k, 1 .. n[k]], for the
# summaries of bench/lammps/run.sh and bench/mpi.sh (prepended to their awk
# programs).
function med(k,   m, i, j, t, a) {
    m = n[k]
    for (i = 1; i <= m; i++) a[i] = v[k, i]
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2
}
