#!/usr/bin/env bash
# The 10-minute random-steering walk (data/scripts/random_10min.json), ipm-only and, with the
# fixture model ($STRIDE_MODEL), full: it completes, the BVH reads back with every frame, the
# metrics have the health figures and no NaN. Kept apart from walk.sh so that `make asan` runs
# it under AddressSanitizer and LeakSanitizer (issue #7: no leaks over a long walk). The
# thresholds (step period, latent variance) are in walk_quality.sh.
# Usage: walk_long.sh <stride-binary> <project-root>
set -u
bin=$1 root=$2
pass=0 fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; sed 's/^/    /' "$tmp/err" 2>/dev/null | head -20; }
script="$root/data/scripts/random_10min.json"
model=${STRIDE_MODEL:-}
modes="ipm-only"
if [ -n "$model" ] && [ -f "$model" ]; then modes="ipm-only full"; else
    echo "skip full: no STRIDE_MODEL (run through ctest for the fixture model)"; fi

# The generator reproduces the shipped file from the seed in its note.
if command -v node >/dev/null; then
    seed=$(sed -n 's/.*gen-random-walk.mjs --seed \([0-9]*\) --minutes \([0-9.]*\).*/\1 \2/p' "$script" | head -1)
    set -- $seed
    if [ $# = 2 ] && node "$root/tools/gen-random-walk.mjs" --seed "$1" --minutes "$2" | cmp -s - "$script"; then
        ok "random_10min.json is what tools/gen-random-walk.mjs --seed $1 writes"
    else
        bad "random_10min.json is what tools/gen-random-walk.mjs writes"
    fi
fi

for mode in $modes; do
    margs=(--mode "$mode")
    [ "$mode" = full ] && margs+=(--model "$model")
    start=$(date +%s.%N)
    "$bin" walk --script "$script" "${margs[@]}" --out "$tmp/long.bvh" --metrics "$tmp/long.json" 2>"$tmp/err"
    rc=$?
    echo "# $mode: $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }') s for the walk and its metrics"
    if [ $rc = 0 ]; then ok "$mode: 10 minutes walked"; else bad "$mode: 10 minutes walked"; continue; fi
    if "$bin" metrics "$tmp/long.bvh" 2>"$tmp/err" | grep -q '"frames": 21600,'; then
        ok "$mode: the BVH reads back with 21600 frames"; else bad "$mode: the BVH reads back with 21600 frames"; fi
    if node -e '
const d = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8")), h = d.health;
for (const k of ["nan", "stance_switches", "step_period_mean_s", "step_period_min_s",
  "step_period_max_s", "longest_without_switch_s", "latent_var_max", "latent_var_train_max",
  "latent_var_ratio", "frames", "seconds"])
  if (!(k in h)) { console.error("missing health." + k); process.exit(1); }
if (h.frames !== 21600 || h.seconds !== 600) { console.error("frames", h.frames); process.exit(1); }
if (h.nan || h.nonfinite_frames !== 0) { console.error("non-finite frames", h.nonfinite_frames); process.exit(1); }
if (d.events.terrains < 2 || d.events.controls < 50) { console.error("events", JSON.stringify(d.events)); process.exit(1); }
console.log(`# ${process.argv[2]}: ${h.stance_switches} switches, period ${h.step_period_mean_s.toFixed(3)} s ` +
  `(${h.step_period_min_s.toFixed(3)}..${h.step_period_max_s.toFixed(3)}), latent var max ${h.latent_var_max}` +
  ` (training max ${h.latent_var_train_max})`);
' "$tmp/long.json" "$mode" 2>"$tmp/err"; then
        ok "$mode: health figures present, no NaN"; else bad "$mode: health figures present, no NaN"; fi
done

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
