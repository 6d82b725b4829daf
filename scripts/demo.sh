#!/usr/bin/env bash
# `make demo`: the main job on the embedded default data.
#  1. a few knowledge-graph queries (shipped ontology, and an on-disk Oxigraph copy)
#  2. the default study: `tog ablate` builds the procedural TaskGrasp on first use, then on the
#     held-out-instance and held-out-task settings (4 folds each) fits the geometry probe and
#     trains SGN, SGN + word embedding and GCNGrasp (the `fast` recipe, early-stopped on
#     validation AUC, at most 15 epochs; GCNGrasp on 3 graph variants for held-out task and as
#     an ensemble of 3 beside its single model on held-out instance), scores Random, and prints
#     the paper's Table 2 and Table 3 layouts with the within-task and same-grasp AUCs
set -euo pipefail
cd "$(dirname "$0")/.."
TOG=.venv/bin/tog
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
step() { printf '\n$ %s\n' "$*"; "$@"; }

step $TOG kg stats --variant tasks --json
step $TOG kg stats --variant tasks+wordnet
step $TOG kg affords mug.n.04 --explain
step $TOG kg affords container.n.01 --explain
step $TOG kg used-for scoop
step $TOG --kg "oxigraph:$work/kgstore" kg init
step $TOG --kg "oxigraph:$work/kgstore" kg affords coffee_mug.n.01

mkdir -p results
step $TOG data make
step $TOG data stats --hist results/task_agreement.png
step $TOG ablate -o results
