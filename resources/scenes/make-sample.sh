#!/usr/bin/env bash
# Rebuilds sample.vxt, the scene the editor opens with no argument: a small
# voxel house on a floor slab, 5 cm voxels, made only with the voxtree CLI.
# usage: make-sample.sh path/to/voxtree
set -euo pipefail
vt=${1:?usage: make-sample.sh path/to/voxtree}
out=$(dirname "$0")/sample.vxt
"$vt" new --levels 7 --voxel-size 0.05 --origin -3.2 0 -3.2 -o "$out" --force >/dev/null
box() { "$vt" "$@" "$out" >/dev/null; }
box fill-box 8 0 8 119 1 119        # floor slab
box fill-box 32 2 32 95 41 95       # house body
box clear-box 34 2 34 93 39 93      # hollow inside
box clear-box 56 2 32 71 25 33      # door
box clear-box 32 20 48 33 31 63     # window, west
box clear-box 94 20 64 95 31 79     # window, east
for i in $(seq 0 15); do            # stepped roof
  box fill-box $((30 + 2 * i)) $((42 + i)) 30 $((97 - 2 * i)) $((42 + i)) 97
done
box fill-box 80 50 40 85 70 45      # chimney
"$vt" info "$out"
