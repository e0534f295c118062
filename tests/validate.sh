#!/bin/sh
# make validate: the checks too long for make test. Runs the quick case to
# the end and checks its outputs against what must hold:
#  - every row of the time series conserves clusters and mass:
#    inserted = resident + falling + removed (mass to 1e-8 relative, the
#    precision of the CSV's 9 significant digits);
#  - the whole settled bed leaves (no arch) and the run ends "bed empty";
#  - discharge times are ordered: 0 < t50 < t90;
#  - the largest overlap while filling stays below 0.5 of the radius;
#  - the ParaView collection lists at least one snapshot per 0.25 s simulated.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$top/out/validate-quick}
rm -rf "$out"
"$top/build/tangle" run "$top/cases/quick.ini" -o "$out"
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=$((fail + 1)); fi; }
rows=$(awk -F, 'NR > 1 {
    if ($4 != $3 + $5 + $6) bad++;
    m = $16 + $17 + $18; d = $15 - m; if (d < 0) d = -d;
    if (d > 1e-8 * $15) badm++;  # the CSV prints 9 significant digits
  } END { print bad + badm + 0 }' "$out/timeseries.csv")
check "clusters and mass conserved in every time-series row ($rows bad rows)" '[ "$rows" -eq 0 ]'
get() { awk -v k="$1" '$1 == k { print $2 }' "$out/summary.txt"; }
check "run ended with the bed empty (end_reason: $(get end_reason) ...)" '[ "$(get end_reason)" = bed ]'
check "no arch" '[ "$(get arched)" = no ]'
check "all settled clusters discharged ($(get discharged_clusters) of $(get settled_clusters))" \
  '[ "$(get discharged_clusters)" = "$(get settled_clusters)" ]'
check "0 < t50 ($(get time_to_50pc_s) s) < t90 ($(get time_to_90pc_s) s)" \
  "awk 'BEGIN { exit !(0 < $(get time_to_50pc_s) && $(get time_to_50pc_s) < $(get time_to_90pc_s)) }'"
check "largest overlap while filling $(get max_overlap_fill_per_radius) R < 0.5 R" \
  "awk 'BEGIN { exit !($(get max_overlap_fill_per_radius) < 0.5) }'"
n=$(grep -c "<DataSet" "$out/snapshots.pvd")
check "snapshots.pvd lists $n snapshots, at least one per 0.25 s of $(get simulated_time_s) s" \
  "awk 'BEGIN { exit !($n >= int($(get simulated_time_s) / 0.25)) }'"
echo "$fail failed"
[ "$fail" -eq 0 ]
