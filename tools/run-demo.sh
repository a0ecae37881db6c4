#!/usr/bin/env bash
# The main job (README): installs what is missing, builds travex, then on the built-in
# courtyard-small world explores with the proposed method (Algorithm 1), drives tour1 with the
# learned and the baseline navigators (and the oracle, on the world's true costs, for reference),
# and prints exploration time, tour times and the speed-up.
# Usage: tools/run-demo.sh [SEED]   (outputs in results/demo/)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/tools/build.sh"
build="${BUILD_DIR:-$here/build}"
travex="$build/tools/travex"
world="$here/datasets/worlds/courtyard-small"
seed="${1:-1}"
out="$here/results/demo"
mkdir -p "$out"

echo "run-demo: exploring courtyard-small (proposed method, seed $seed) ..."
"$travex" explore --world "$world" --method proposed --seed "$seed" --out "$out/explore" --progress
for nav in learned baseline; do
  echo "run-demo: tour1 with the $nav navigator ..."
  "$travex" tour --world "$world" --tour tour1 --navigator "$nav" --model "$out/explore/model" \
    --seed "$seed" --out "$out/tour1-$nav" >/dev/null
done
echo "run-demo: tour1 with the oracle navigator (the world's true costs) ..."
"$travex" tour --world "$world" --tour tour1 --navigator oracle --seed "$seed" \
  --out "$out/tour1-oracle" >/dev/null

python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
e = json.load(open(os.path.join(out, "explore", "summary.json")))
l = json.load(open(os.path.join(out, "tour1-learned", "summary.json")))
b = json.load(open(os.path.join(out, "tour1-baseline", "summary.json")))
o = json.load(open(os.path.join(out, "tour1-oracle", "summary.json")))
print()
print("courtyard-small, seed %d" % e["seed"])
print("  exploration (proposed): %8.1f s simulated  finished=%s (%s)  wall %.1f s"
      % (e["exploration_time_s"], e["finished"], e["reason"], e["wall_time_s"]))
def seg(s): return " ".join("%6.1f" % x for x in s["segments_s"])
print("  tour1 learned:          %8.1f s   segments %s  reached=%s" % (l["total_s"], seg(l), l["reached"]))
print("  tour1 baseline:         %8.1f s   segments %s  reached=%s" % (b["total_s"], seg(b), b["reached"]))
print("  tour1 oracle:           %8.1f s   segments %s  reached=%s  (true costs)" % (o["total_s"], seg(o), o["reached"]))
if b["total_s"] > 0 and l["reached"] and b["reached"]:
    print("  speed-up learned vs baseline: %.2fx (learned/baseline = %.2f)"
          % (b["total_s"] / l["total_s"], l["total_s"] / b["total_s"]))
if o["total_s"] > 0 and l["reached"] and o["reached"]:
    print("  learned vs oracle: learned/oracle = %.2f (1 = as good as knowing the true costs)"
          % (l["total_s"] / o["total_s"]))
print()
print("figures:  %s/explore/figures/*.png (costs, gaits, clusters, GP uncertainty, path)" % out)
print("map:      %s/explore/map/ (octomap.ot, grid/grid.tif + grid.yaml, PNGs)" % out)
print("tours:    %s/tour1-*/tour_path.png" % out)
PY
