#!/usr/bin/env bash
# stairs_sweep.sh - how the stairs walk depends on where in its gait the character reaches the
# first step. Runs `stride walk` on data/scripts/stairs.json with the whole staircase moved
# along the walk by each offset (default 0 to 0.55 m in 0.05 m steps, about one step length),
# and prints per offset: recoveries, M4 penetration and floating, M10 nosing clearance, stance
# overhang and COM reversal per flight, and whether the stairs targets hold (no recovery,
# penetration and floating at most 5 mm, clearance at least 2 cm, overhang at most 0.2).
#
#   tools/stairs_sweep.sh [--bin build/release/stride] [--model data/models/default.gpdm]
#                         [--mode full|ipm-only] [--offsets "0 0.1 0.2"]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/release/stride model=$root/data/models/default.gpdm mode=full
offsets="0 0.05 0.1 0.15 0.2 0.25 0.3 0.35 0.4 0.45 0.5 0.55"
while [ $# -gt 0 ]; do
    case $1 in
    --bin) bin=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --offsets) offsets=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "stairs_sweep.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
[ -x "$bin" ] || { echo "stairs_sweep.sh: no stride binary at $bin (make build, or --bin)" >&2; exit 1; }
margs=(--mode "$mode")
if [ "$mode" != ipm-only ]; then
    [ -f "$model" ] || { echo "stairs_sweep.sh: no model at $model (stride train, or --model)" >&2; exit 1; }
    margs+=(--model "$model")
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 total=0
for d in $offsets; do
    node -e '
const fs = require("fs"), [src, d, out] = process.argv.slice(1);
const s = JSON.parse(fs.readFileSync(src, "utf8"));
for (const e of s)
  if (e.msg.type === "terrain" && e.msg.features)
    for (const f of e.msg.features) f.z = Math.round((f.z + Number(d)) * 1e4) / 1e4;
fs.writeFileSync(out, JSON.stringify(s));
' "$root/data/scripts/stairs.json" "$d" "$tmp/s.json"
    "$bin" walk --script "$tmp/s.json" "${margs[@]}" --out "$tmp/w.bvh" --metrics "$tmp/m.json" \
        >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
    total=$((total + 1))
    if node -e '
const m = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8")), st = m.stairs;
const ok = m.controller.recoveries === 0 && m.penetration.max_mm <= 5 && m.floating.max_mm <= 5 &&
  st.clearance_min_m !== null && st.clearance_min_m >= 0.02 && st.overhang_max <= 0.2;
const rev = st.flight_list.map((f) => f.reversal_mm.toFixed(1)).join(" / ");
console.log(`offset ${process.argv[2].padEnd(5)} ${ok ? "ok  " : "FAIL"} recoveries ${m.controller.recoveries}` +
  ` penetration ${m.penetration.max_mm.toFixed(1)} mm floating ${m.floating.max_mm.toFixed(1)} mm` +
  ` clearance ${st.clearance_min_m === null ? "n/a" : (100 * st.clearance_min_m).toFixed(1) + " cm"}` +
  ` overhang ${st.overhang_max.toFixed(2)} COM reversal ${rev} mm`);
process.exit(ok ? 0 : 1);
' "$tmp/m.json" "$d"; then pass=$((pass + 1)); fi
done
echo "$pass of $total offsets meet the stairs targets ($mode)"
