#!/usr/bin/env bash
# Deployment files against the real daemon (no Docker engine or cluster runs here):
# - every `stride serve` option the Dockerfile, compose.yaml and the k8s Deployment pass
#   exists in `stride serve --help`;
# - the YAML parses and the pieces agree (probe paths, ports, kustomization resources);
# - the daemon starts with each of those argument lists (host and port moved to loopback,
#   the model and viewer paths pointed at local stand-ins), the Dockerfile's HEALTHCHECK
#   command passes against it, /readyz answers, and SIGTERM stops it with status 0.
# Usage: deploy.sh <stride-binary> <project-root>
set -u
bin=$1
root=$(cd "$2" && pwd)
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok   $*"; }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The three argument lists, as JSON arrays, extracted by python3 (yaml is in Debian's python3).
python3 - "$root" >"$tmp/args" 2>"$tmp/py.err" <<'EOF'
import json, re, sys, yaml, os
root = sys.argv[1]
d = os.path.join(root, 'docker')
df = open(os.path.join(d, 'Dockerfile')).read()
cmd = json.loads(re.search(r'^CMD\s+(\[.*\])\s*$', df, re.M).group(1))
ent = json.loads(re.search(r'^ENTRYPOINT\s+(\[.*\])\s*$', df, re.M).group(1))
assert ent[-1] == 'serve', 'ENTRYPOINT must run stride serve'
compose = yaml.safe_load(open(os.path.join(d, 'compose.yaml')))
assert set(compose['services']) >= {'stride', 'nginx'}
cc = compose['services']['stride']['command']
docs = {}
for f in sorted(os.listdir(os.path.join(d, 'k8s'))):
    for doc in yaml.safe_load_all(open(os.path.join(d, 'k8s', f))):
        docs[doc['kind']] = doc
kust = docs['Kustomization']
for r in kust['resources']:
    assert os.path.exists(os.path.join(d, 'k8s', r)), f'kustomization lists missing {r}'
dep = docs['Deployment']['spec']['template']['spec']['containers'][0]
assert dep['readinessProbe']['httpGet']['path'] == '/readyz'
assert dep['livenessProbe']['httpGet']['path'] == '/healthz'
assert 'preStop' in dep['lifecycle']
ports = {p['name']: p['containerPort'] for p in dep['ports']}
svc = docs['Service']['spec']['ports'][0]
assert svc['targetPort'] in ports, 'Service targetPort names no container port'
ing = docs['Ingress']['spec']['rules'][0]['http']['paths'][0]['backend']['service']
assert ing['name'] == docs['Service']['metadata']['name']
assert docs['HorizontalPodAutoscaler']['spec']['scaleTargetRef']['name'] == docs['Deployment']['metadata']['name']
# The daemon's port in each place must be the container port the probes and Service use.
for name, a in (('Dockerfile', cmd), ('compose', cc), ('k8s', dep['args'])):
    assert a[a.index('--port') + 1] == str(ports['http']), f'{name}: --port differs from the container port'
print(json.dumps({'Dockerfile': cmd, 'compose': cc, 'k8s': dep['args']}))
EOF
if [ -s "$tmp/args" ]; then ok "YAML parses; probes, ports, Service, Ingress, HPA and kustomization agree"
else bad "deployment files: $(tail -1 "$tmp/py.err")"; echo "$pass passed, $fail failed"; exit 1; fi

"$bin" serve --help >"$tmp/help"
mkdir -p "$tmp/web" && echo '<!doctype html><title>stand-in</title>' >"$tmp/web/index.html"
hc=$(sed -n 's/^ *CMD \(bash -c .*\)$/\1/p' "$root/docker/Dockerfile")
case $hc in *8080*/healthz*) ;; *) bad "no HEALTHCHECK command on port 8080 asking /healthz found in the Dockerfile"; hc=false ;; esac

for where in Dockerfile compose k8s; do
    mapfile -t args < <(python3 -c 'import json,sys; print("\n".join(json.load(open(sys.argv[1]))[sys.argv[2]]))' "$tmp/args" "$where")
    unknown=""
    for a in "${args[@]}"; do
        case $a in --*) grep -qE "^  $a( |$)" "$tmp/help" || unknown="$unknown $a" ;; esac
    done
    if [ -z "$unknown" ]; then ok "$where: every option exists in stride serve --help"; else bad "$where: unknown options:$unknown"; fi

    # Run it: loopback, a free port, local stand-ins for the image's paths. The model file is
    # dropped (the image trains it at build time; none exists here).
    run=()
    for ((i = 0; i < ${#args[@]}; i++)); do
        case ${args[i]} in
        --host) run+=(--host 127.0.0.1); i=$((i + 1)) ;;
        --port) run+=(--port 0); i=$((i + 1)) ;;
        --model) i=$((i + 1)) ;;
        --web) run+=(--web "$tmp/web"); i=$((i + 1)) ;;
        *) run+=("${args[i]}") ;;
        esac
    done
    rm -f "$tmp/port"
    "$bin" serve "${run[@]}" --port-file "$tmp/port" >"$tmp/out" 2>&1 &
    pid=$!
    for _ in $(seq 50); do [ -s "$tmp/port" ] && break; sleep 0.1; done
    if [ ! -s "$tmp/port" ]; then bad "$where: the daemon did not start with ${run[*]}"; cat "$tmp/out"; kill $pid 2>/dev/null; continue; fi
    port=$(cat "$tmp/port")
    # The HEALTHCHECK command itself, with its port moved to this daemon's.
    if bash -c "${hc//8080/$port}" 2>/dev/null; then ok "$where: Dockerfile HEALTHCHECK passes"; else bad "$where: HEALTHCHECK fails"; fi
    code=$(exec 3<>"/dev/tcp/127.0.0.1/$port" && printf 'GET /readyz HTTP/1.0\r\n\r\n' >&3 && head -1 <&3 | cut -d' ' -f2)
    [ "$code" = 200 ] && ok "$where: /readyz 200" || bad "$where: /readyz $code"
    code=$(exec 3<>"/dev/tcp/127.0.0.1/$port" && printf 'GET / HTTP/1.0\r\n\r\n' >&3 && head -1 <&3 | cut -d' ' -f2)
    [ "$code" = 200 ] && ok "$where: viewer files served" || bad "$where: GET / $code"
    kill -TERM $pid
    wait $pid
    rc=$?
    [ $rc = 0 ] && ok "$where: SIGTERM, exit 0" || bad "$where: exit $rc after SIGTERM"
done
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
