#!/usr/bin/env bash
# Side-by-side timing of whole post-flutter optimizations (issue 9): the four paper studies
# (PSO 30 x 40, N = 6, 900 s at 57 and 65 m/s) with two builds of `optimize`, one after the
# other on the same machine, each into a fresh folder. Prints wall and CPU seconds and the best
# objective of each; compare result.json files with `diff` or the printed objectives.
#
#   benches/compare_studies.sh BASELINE_OPTIMIZE NEW_OPTIMIZE [STUDY ...]
#
# BASELINE_OPTIMIZE: e.g. a binary built from the commit before the change
# (git worktree add /tmp/base <commit>; cargo build --release in it).
set -euo pipefail
cd "$(dirname "$0")/.."
base=$1 new=$2
shift 2
studies=("$@")
if [ ${#studies[@]} -eq 0 ]; then
  studies=("h-paper 0.001" "h-paper 0.01" "ve-paper 0.001" "ve-paper 0.01")
fi
out=$(mktemp -d /tmp/compare-studies.XXXX)
for s in "${studies[@]}"; do
  read -r name mass <<<"$s"
  for which in base new; do
    bin=$base; [ "$which" = new ] && bin=$new
    dir="$out/$which-$name-$mass"
    /usr/bin/time -f "%e %U" -o "$dir.time" "$bin" --quiet "configs/optimize/$name.json" \
      --mass-fraction "$mass" --out "$dir" >/dev/null
    read -r wall cpu <"$dir.time"
    best=$(python3 -c "import json;print(json.load(open('$dir/result.json'))['best_objective'])")
    printf '%-9s %-6s %-5s wall %8.1f s  cpu %8.1f s  best %s\n' "$name" "$mass" "$which" "$wall" "$cpu" "$best"
  done
done
echo "results in $out"
