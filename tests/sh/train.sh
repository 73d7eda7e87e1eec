#!/usr/bin/env bash
# `stride train`: options, usage errors, the --json line, progress lines, bad files named with
# their line, the default paths, and bit-identical models from the same data and seed.
# Usage: train.sh <stride-binary> <project-root>
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
root=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -f "$tmp/out" ] && sed 's/^/  /' "$tmp/out" | head -20; }
expect() { # expect <status> <description> <args...>
    local want=$1 what=$2; shift 2
    "$bin" "$@" >"$tmp/out" 2>&1
    local got=$?
    if [ "$got" = "$want" ]; then ok "$what"; else bad "$what (exit $got, want $want)"; fi
}

expect 0 "train --help" train --help
grep -q -- "--iters" "$tmp/out" && ok "help lists --iters" || bad "help lists --iters"
expect 2 "missing value is a usage error" train --iters
expect 2 "bad number is a usage error" train --iters 12x
expect 2 "bad thread count is a usage error" train --threads 3
expect 2 "unknown option is a usage error" train --frobnicate

# A short run on the four clips: one JSON line, plain progress lines (stderr is not a tty).
(cd "$root" && OPENBLAS_NUM_THREADS=1 "$bin" train --iters 20 --out "$tmp/a.gpdm" --json \
    >"$tmp/json" 2>"$tmp/progress")
st=$?
[ "$st" = 0 ] && ok "train --iters 20 succeeds" || bad "train --iters 20 succeeds (exit $st)"
re='^\{"frames":475,"dim_obs":31,"dim_latent":4,"iters":20,"seconds":[0-9.eE+-]+,"objective":-?[0-9.eE+-]+,"model":"[^"]*a\.gpdm"\}$'
if [ "$(wc -l <"$tmp/json")" = 1 ] && grep -Eq "$re" "$tmp/json"; then ok "one JSON result line"
else bad "one JSON result line: $(cat "$tmp/json")"; fi
grep -q "train: iteration 20/20 objective" "$tmp/progress" && ok "plain progress lines" \
    || bad "plain progress lines"
[ -s "$tmp/a.gpdm" ] && [ "$(head -c 8 "$tmp/a.gpdm")" = "STRDGPDM" ] && ok "model file written" \
    || bad "model file written"

# Same data and seed: bit-identical model, with one thread or two.
(cd "$root" && OPENBLAS_NUM_THREADS=1 "$bin" train --iters 20 --threads 1 --out "$tmp/b.gpdm" \
    --quiet)
cmp -s "$tmp/a.gpdm" "$tmp/b.gpdm" && ok "deterministic: same model bit for bit" \
    || bad "deterministic: same model bit for bit"
(cd "$root" && "$bin" train --iters 20 --seed 5 --out "$tmp/c.gpdm" --quiet)
cmp -s "$tmp/a.gpdm" "$tmp/c.gpdm" && bad "another seed gives another model" \
    || ok "another seed gives another model"

# Bad inputs are named, with the line for a malformed BVH; nothing is written.
head -n 40 "$root/data/mocap/16_15_walk.bvh" >"$tmp/cut.bvh"
expect 1 "truncated BVH fails" train --iters 5 --out "$tmp/bad.gpdm" "$tmp/cut.bvh"
grep -Eq "cut\.bvh:[0-9]+: " "$tmp/out" && ok "error names the file and line" \
    || bad "error names the file and line"
[ ! -e "$tmp/bad.gpdm" ] && ok "no model written on error" || bad "no model written on error"
expect 1 "missing file fails" train --iters 5 --out "$tmp/bad.gpdm" "$tmp/nope.bvh"
grep -q "nope.bvh" "$tmp/out" && ok "error names the missing file" \
    || bad "error names the missing file"

# Defaults: data/mocap/*.bvh and data/models/default.gpdm under the working directory.
mkdir -p "$tmp/proj/data/mocap"
cp "$root/data/mocap/16_15_walk.bvh" "$root/data/mocap/16_16_walk.bvh" "$tmp/proj/data/mocap/"
(cd "$tmp/proj" && "$bin" train --iters 3 --quiet --json >"$tmp/json2")
[ -s "$tmp/proj/data/models/default.gpdm" ] && grep -q '"frames":244' "$tmp/json2" \
    && ok "default data and model paths" || bad "default data and model paths: $(cat "$tmp/json2")"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
