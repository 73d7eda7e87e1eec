#!/usr/bin/env bash
# The reference client (clients/stride-client) against a real server: it reads hello, decodes
# binary frames, steers from a script, prints joint world positions rebuilt from the hello
# skeleton, and exits 0 after `quit`. Also its load mode, briefly.
# Usage: client.sh <stride-binary> <project-root>
set -u
bin=$1
client=$(dirname "$bin")/clients/stride-client
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
if [ ! -x "$client" ]; then echo "skip: $client not built"; echo "0 passed, 0 failed"; exit 0; fi
tmp=$(mktemp -d)
"$bin" serve --host 127.0.0.1 --port 0 --port-file "$tmp/port" >"$tmp/server.log" 2>&1 &
srv=$!
trap 'kill "$srv" 2>/dev/null; wait "$srv" 2>/dev/null; rm -rf "$tmp"' EXIT
for _ in $(seq 100); do [ -s "$tmp/port" ] && break; sleep 0.05; done
port=$(cat "$tmp/port")

printf '# turn toward +X, then stop\nwait 0.3\ndir 1 0\nwait 2.5\nreset\nwait 0.5\nquit\n' >"$tmp/script"
if timeout 20 "$client" --port "$port" --script "$tmp/script" --print-every 6 >"$tmp/out" 2>"$tmp/err"; then
    ok "client exits 0 after quit"
else
    bad "client exit status"; cat "$tmp/err"
fi
grep -q "hello: 19 joints, 31 DOFs" "$tmp/err" && ok "hello parsed" || bad "hello parsed"
lines=$(wc -l <"$tmp/out")
[ "$lines" -ge 15 ] && ok "printed $lines frames" || bad "printed $lines frames"
# Every printed frame is JSON with 19 joints; feet near the floor, head above the pelvis; the
# character moved toward +X after the dir command.
if python3 - "$tmp/out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
for r in rows:
    j = r["joints"]
    assert len(j) == 19, len(j)
    assert j["head"][1] > j["torso"][1] + 0.3
    for f in ("footl", "footr"):
        assert -0.05 < j[f][1] < 0.35, j[f]
    assert r["stance"] in ("left", "right")
seqs = [r["seq"] for r in rows]
assert seqs == sorted(seqs) and all(s % 6 == 0 for s in seqs)
xs = [r["joints"]["torso"][0] for r in rows if 1.5 < r["t"] < 3.0]
assert xs and max(xs) - min(xs) > 0.5, xs
PY
then ok "joint positions plausible and steered"; else bad "joint positions"; fi

# Load mode: 20 clients for 2 s, all at 36 FPS.
if timeout 30 "$client" --port "$port" --clients 20 --duration 2 --warmup 0.5 --report --quiet \
    >"$tmp/load.json" 2>"$tmp/load.err" &&
    python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['clients']==20 and r['fps_min']>=34 and r['connect_failures']==0, r" "$tmp/load.json"; then
    ok "load mode: 20 clients"
else
    bad "load mode"; cat "$tmp/load.err" "$tmp/load.json"
fi
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
