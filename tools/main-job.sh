#!/usr/bin/env bash
# README command 1: install the dependencies, build, and run the main job — the N = 6
# pipeline end to end:
#   enumerate (γ = 0 catalog: 20 classes, 68 states) → explore (kick every class and
#   re-jam until the kicks rarely find anything new: an independent completeness check
#   of the catalog) → transitions (shear every state
#   by one strain unit, identify where it lands) → orbits (periodic orbits, transients,
#   basins) → report folder out/n6/ with the tables (*.txt, *.json), plots (PNG), a drawn
#   packing (state0.png), the map as GraphML and report.html (the N = 6 part of
#   tools/reproduce.sh's report: one page, figures inline).
# File schemas: data/SCHEMA.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
msfam=./build/tools/msfam
out=out/n6
mkdir -p "$out"
"$msfam" enumerate --n 6 --gamma 0 --trials 20000 --seed 1 -o "$out/catalog.h5" | tee "$out/catalog.txt"
"$msfam" explore --catalog "$out/catalog.h5" -o "$out/explored.h5" > "$out/explore.txt"
head -n 1 "$out/explore.txt"
"$msfam" transitions --catalog "$out/catalog.h5" -o "$out/map.h5" --json > "$out/map.json"
"$msfam" orbits --map "$out/map.h5" -o "$out/orbits.h5" | tee "$out/orbits.txt"
/usr/bin/python3 tools/plot_orbits.py "$out/orbits.h5" -o "$out" --prefix orbits
"$msfam" draw --catalog "$out/catalog.h5" --index 0 -o "$out/state0.png"
"$msfam" export --map "$out/map.h5" --format graphml -o "$out/map.graphml"
/usr/bin/python3 tools/report_html.py "$(dirname "$out")" -o "$out/report.html" >/dev/null
echo "report: $out/report.html (tables beside the published values, figures inline); also catalog.txt, explore.txt, map.json, orbits.txt, PNG plots, map.graphml"
