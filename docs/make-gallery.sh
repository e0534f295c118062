#!/usr/bin/env bash
# Regenerates the pictures of docs/gallery.md.
#
#   docs/make-gallery.sh [RUN_DIR]
#
# Always: the 18 shapes of the paper (docs/img/shape-*.png), by `tangle
# shape ... --png`. With RUN_DIR (a finished run of the quick case made with
# run.snapshot_interval > 0, e.g. out/quick): docs/img/quick-plot.png (tangle
# plot) and docs/img/quick-render.png (tangle render at the moment half of
# the settled bed had left, summary.txt's time_to_50pc_s; 1 s after the
# opening if the summary has no such time).
# The tangle program: $TANGLE, else build/tangle (make build).
set -euo pipefail
cd "$(dirname "$0")/.."
TANGLE=${TANGLE:-build/tangle}
if [ ! -x "$TANGLE" ]; then
  echo "make-gallery: no tangle program at $TANGLE (run make build, or set TANGLE)" >&2
  exit 2
fi
mkdir -p docs/img
for ab in 2:6 3:4; do
  for beta in 60 90 120 150; do
    "$TANGLE" shape "u($ab,$beta)" --png "docs/img/shape-u-${ab/:/-}-$beta.png" --size 360 >/dev/null
  done
  for theta in 0 45 90 135 180; do
    "$TANGLE" shape "z($ab,$theta)" --png "docs/img/shape-z-${ab/:/-}-$theta.png" --size 360 >/dev/null
  done
done
echo "make-gallery: wrote docs/img/shape-*.png"
if [ $# -ge 1 ]; then
  run=$1
  if [ ! -f "$run/summary.txt" ]; then
    echo "make-gallery: $run/summary.txt not found: is the run finished?" >&2
    exit 2
  fi
  "$TANGLE" plot "$run" -o docs/img/quick-plot.png
  t=$(awk '$1=="time_to_50pc_s" && $2 ~ /^[0-9]*[.]?[0-9]+([eE][-+]?[0-9]+)?$/ {print $2}' "$run/summary.txt")
  "$TANGLE" render "$run" --since-open "${t:-1}" -o docs/img/quick-render.png
fi
