#!/usr/bin/env bash
# The stairs walk (data/scripts/stairs.json) reached at 12 points of the gait, on the default
# model trained here ($STRIDE_DEFAULT_MODEL, the ctest fixture): every offset meets the stairs
# targets in full and ipm-only mode (tools/stairs_sweep.sh). The small fixture model of the
# other tests does not show the phase failures this guards against (before keep_short and
# foot_place's fallback: 4 of 12 offsets in full mode).
# Usage: stairs_phase.sh <stride-binary> <project-root>
set -u
bin=$1 root=$2
model=${STRIDE_DEFAULT_MODEL:-}
if [ -z "$model" ] || [ ! -f "$model" ]; then
    echo "FAIL no default model (STRIDE_DEFAULT_MODEL; run through ctest for the fixture)"
    exit 1
fi
pass=0 fail=0
for mode in full ipm-only; do
    out=$(bash "$root/tools/stairs_sweep.sh" --bin "$bin" --model "$model" --mode "$mode" 2>&1)
    echo "$out" | sed 's/^/    /'
    if echo "$out" | tail -1 | grep -q '^12 of 12 offsets'; then
        pass=$((pass + 1)); echo "ok   $mode: every offset meets the stairs targets"
    else
        fail=$((fail + 1)); echo "FAIL $mode: $(echo "$out" | tail -1)"
    fi
done
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
