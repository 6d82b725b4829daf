#!/usr/bin/env bash
# `make demo`: the knowledge-graph examples of the README, end to end, on the shipped ontology.
# (Until the experiment pipeline lands this is the main job.)
set -euo pipefail
cd "$(dirname "$0")/.."
TOG=.venv/bin/tog
work=$(mktemp -d)
server_pid=""
cleanup() { [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
step() { printf '\n$ %s\n' "$*"; "$@"; }

step $TOG kg stats --variant tasks --json
step $TOG kg stats --variant wordnet
step $TOG kg stats --variant tasks+wordnet
step $TOG kg affords mug.n.04
step $TOG kg affords mug.n.04 --explain
step $TOG kg affords container.n.01 --explain
step $TOG kg used-for scoop
step $TOG kg show container.n.01
step $TOG kg export --format graphml -o "$work/taskgrasp.graphml"
step $TOG kg sparql 'SELECT ?task WHERE { GRAPH ?g { <https://w3id.org/tog/synset/ladle.n.01> <https://w3id.org/tog/vocab#usedFor> ?task } } ORDER BY ?task LIMIT 5'
step $TOG --kg "oxigraph:$work/kgstore" kg init
step $TOG --kg "oxigraph:$work/kgstore" kg affords coffee_mug.n.01

port=$(.venv/bin/python -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
.venv/bin/oxigraph serve --location "$work/server" --bind "127.0.0.1:$port" >/dev/null 2>&1 &
server_pid=$!
.venv/bin/python - "$port" <<'PY'
import sys, time, urllib.request
for _ in range(200):
    try:
        urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/query?query=ASK%7B%7D", timeout=1); break
    except OSError:
        time.sleep(0.05)
PY
step $TOG --kg "http://127.0.0.1:$port" kg init
step $TOG --kg "http://127.0.0.1:$port" kg stats
