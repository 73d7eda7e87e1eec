#!/usr/bin/env bash
# bench/load.sh - the load benchmark: N scripted clients (clients/stride-client in load mode)
# against a `stride serve` started here on 127.0.0.1, for JSON and binary frames. Prints per
# client FPS, p50/p99/max inter-frame gap, dropped frames, server CPU and memory per session,
# and the load generator's own CPU (it runs on the same machine).
#
# usage: bench/load.sh [--clients N] [--duration S] [--formats "binary json"] [--threads T]
#                      [--build DIR] [--fps F] [--model FILE|none]
# The model defaults to data/models/default.gpdm (full mode); --model none runs ipm-only.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
clients=1000 duration=20 formats="binary json" threads="" build="$root/build/release" fps=36
model=$root/data/models/default.gpdm
while [ $# -gt 0 ]; do
    case $1 in
    --clients) clients=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --formats) formats=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --fps) fps=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "load.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
stride=$build/stride client=$build/clients/stride-client
for b in "$stride" "$client"; do
    [ -x "$b" ] || { echo "load.sh: $b not built (cmake --build $build)" >&2; exit 1; }
done
ulimit -n "$(ulimit -Hn)" 2>/dev/null || true
need=$((clients + 64))
[ "$(ulimit -n)" -ge "$need" ] || { echo "load.sh: ulimit -n $(ulimit -n) < $need" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'kill "$srv" 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$tmp"' EXIT
args=(serve --host 127.0.0.1 --port 0 --fps "$fps" --max-sessions $((clients + 16))
      --max-per-ip $((clients + 16)) --port-file "$tmp/port")
[ -n "$threads" ] && args+=(--threads "$threads")
if [ "$model" != none ]; then
    [ -f "$model" ] || { echo "load.sh: no model at $model (stride train, or --model none)" >&2; exit 1; }
    args+=(--model "$model")
fi
OPENBLAS_NUM_THREADS=1 "$stride" "${args[@]}" >"$tmp/server.log" 2>&1 &
srv=$!
for _ in $(seq 100); do [ -s "$tmp/port" ] && break; sleep 0.05; done
port=$(cat "$tmp/port")
echo "server pid $srv on port $port: $(head -1 "$tmp/server.log")"
for fmt in $formats; do
    echo "== $clients clients, $fmt frames, ${duration} s"
    "$client" --port "$port" --clients "$clients" --duration "$duration" --format "$fmt" \
        --server-pid "$srv" --report --quiet >"$tmp/$fmt.json"
    echo "   json: $(cat "$tmp/$fmt.json")"
    if command -v curl >/dev/null; then
        curl -s "http://127.0.0.1:$port/metrics" |
            grep -E '^stride_(frames_dropped|tick_overruns|worker_load)|(lateness|wait)_seconds_(bucket\{le="0.0(01|05|1|2|5)"\}|count)' |
            tr '\n' ' ' | sed 's/^/   server (cumulative): /'
        echo
    fi
    sleep 1
done
kill -TERM "$srv"
wait "$srv" && echo "server exited 0"
