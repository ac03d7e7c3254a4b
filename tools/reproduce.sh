#!/usr/bin/env bash
# Regenerates what msfam reproduces of the paper for N = 4 and N = 6 and writes one
# self-contained HTML report (figures inline) with the tables beside the published
# values (docs/methods.md §4, §7):
#   counts N_s / N_s^p at γ = 0 (N = 4, 6) and N_s^p at γ = 0.23 (N = 6); the N = 6
#   transition catalog (one strain unit from each of the 68 states) and the orbit tables
#   (N = 4, 6) with the tree diagrams; φ_J(γ) under shear (N = 6); a drawn packing and a
#   drawn shear event; the N = 4 family map with its length, curvature and N_s^p(γ)
#   figures (N = 6 with --families-n6: about 30 min of one core, bench/RESULTS.md); the
#   tapping model's branches; each catalog state's probability against φ_J.
#
#   tools/reproduce.sh [-o OUTDIR] [--msfam BIN] [--quick] [--families-n6] [--threads K]
#
# --quick: a shorter shear (to γ = 0.3), 10^4 trials at γ = 0.23 and a coarser N = 4 family
# enumeration; the same tables (the counts still reach the published values).
# Needs the build (tools/build.sh) and Debian's python3 with numpy, h5py, matplotlib.
# Every command run is appended to OUTDIR/commands.txt; the report is OUTDIR/report.html.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/out/reproduce"
msfam="$root/build/tools/msfam"
quick=0 fam6=0 threads=0
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift 2 ;;
    --msfam) msfam="$2"; shift 2 ;;
    --quick) quick=1; shift ;;
    --families-n6) fam6=1; shift ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "reproduce.sh: error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$msfam" ] || { echo "reproduce.sh: error: no msfam binary at $msfam (run tools/build.sh or pass --msfam)" >&2; exit 2; }
py=/usr/bin/python3
mkdir -p "$out/n4" "$out/n6"
: >"$out/commands.txt"
run() {  # run CMD… > stdout file given as first argument ('-' for none)
  local sink="$1"; shift
  echo "$*" >>"$out/commands.txt"
  if [ "$sink" = - ]; then "$@" >/dev/null; else "$@" >"$sink"; fi
}
t4=5000 t6=20000 t23=20000 gmax=1 fam4_trials=2000
if [ $quick -eq 1 ]; then t23=10000 gmax=0.3 fam4_trials=500; fi
th=(--threads "$threads")
[ "$threads" = 0 ] && th=()

for n in 4 6; do
  t=$([ $n = 4 ] && echo $t4 || echo $t6)
  run "$out/n$n/catalog.json" "$msfam" enumerate --n $n --gamma 0 --trials $t --seed 1 "${th[@]}" --json -o "$out/n$n/catalog.h5"
  run "$out/n$n/map.json" "$msfam" transitions --catalog "$out/n$n/catalog.h5" "${th[@]}" --json -o "$out/n$n/map.h5"
  run "$out/n$n/orbits.json" "$msfam" orbits --map "$out/n$n/map.h5" --json -o "$out/n$n/orbits.h5"
  run - $py "$root/tools/plot_orbits.py" "$out/n$n/orbits.h5" -o "$out/n$n" --prefix orbits
  run - "$msfam" export --map "$out/n$n/map.h5" --format graphml -o "$out/n$n/map.graphml"
done
run "$out/n6/catalog_gamma0.23.json" "$msfam" enumerate --n 6 --gamma 0.23 --trials $t23 --seed 1 "${th[@]}" --json \
  -o "$out/n6/catalog_gamma0.23.h5"
# Shear: states 0 (the densest) and the last (the loosest) of the catalog, frames at
# every step so that an event can be drawn.
last=$(( $($py -c 'import json,sys; print(json.load(open(sys.argv[1]))["distinct_polarized"])' "$out/n6/catalog.json") - 1 ))
run "$out/n6/shear.json" "$msfam" shear --in "$out/n6/catalog.h5" --index 0 --index "$last" --gamma-max $gmax \
  --dgamma 0.001 --frame-stride 1 "${th[@]}" --json -o "$out/n6/shear.h5"
run - $py "$root/tools/plot_shear.py" "$out/n6/shear.h5" -o "$out/n6/phi_gamma.png"
run - "$msfam" draw --catalog "$out/n6/catalog.h5" --index 0 -o "$out/n6/state0.png"
event=$($py -c '
import sys; sys.path.insert(0, sys.argv[2]); import msfam
t = msfam.load(sys.argv[1]); e = t.paths[0].events
rows = [k for k in range(len(e["step"])) if e["n_lost"][k] > 0 and e["n_gained"][k] > 0]
print(rows[0] if rows else (0 if len(e["step"]) else -1))' "$out/n6/shear.h5" "$root/python")
[ "$event" -ge 0 ] && run - "$msfam" draw --trajectory "$out/n6/shear.h5" --event "$event" -o "$out/n6/event.png"
# Tapping model with the defaults of docs/methods.md §8 (--quick: 100 steps per λ).
tap_steps=$([ $quick -eq 1 ] && echo 100 || echo 500)
run "$out/tapping.json" "$msfam" master tap --steps-per-lambda $tap_steps --seed 1 "${th[@]}" --json -o "$out/tapping.h5"
run - $py "$root/tools/plot_master.py" tap "$out/tapping.h5" -o "$out/tapping.png"
run "$out/n4/families.json" "$msfam" families --n 4 --gamma-range 0:0.5 --trials $fam4_trials --seed 1 "${th[@]}" \
  --json -o "$out/n4/families.h5"
run - $py "$root/tools/plot_families.py" "$out/n4/families.h5" -o "$out/n4" --prefix families
if [ $fam6 -eq 1 ]; then
  run "$out/n6/families.json" "$msfam" families --n 6 --gamma-range 0:0.5 --trials 40000 --until-complete 5e-5 \
    --refine-rounds 8 --seed 1 "${th[@]}" --json -o "$out/n6/families.h5"
  run - $py "$root/tools/plot_families.py" "$out/n6/families.h5" -o "$out/n6" --prefix families
fi
$py "$root/tools/report_html.py" "$out" >/dev/null
echo "report: $out/report.html"
