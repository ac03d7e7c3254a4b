#!/usr/bin/env bash
# msfam export --map / --family-graph --format graphml|edges, read back with NetworkX
# (Debian python3-networkx) by check_graph.py: node and edge counts, attributes, edges
# equal to the HDF5 file's. Bad input exits 2.
source "$(dirname "$0")/setup.sh"
$py -c 'import networkx' 2>/dev/null || { echo "FAIL python3-networkx is not installed (tools/install-deps.sh)"; exit 1; }
run() { "$@" >/dev/null 2>"$dir/err" || { echo "FAIL $*: $(cat "$dir/err")"; exit 1; }; }
run "$msfam" enumerate --n 6 --trials 400 --seed 1 --threads 2 -o "$dir/cat.h5"
run "$msfam" transitions --catalog "$dir/cat.h5" --threads 2 -o "$dir/map.h5"
run "$msfam" enumerate --n 4 --trials 300 --seed 1 --threads 2 -o "$dir/cat4.h5"
run "$msfam" shear --in "$dir/cat4.h5" --all --gamma-max 0.2 --dgamma 0.01 --threads 2 -o "$dir/traj4.h5"
run "$msfam" families --n 4 --gamma-range 0:0.2 --dgamma 0.05 --seed 1 --threads 2 -o "$dir/fam4.h5"
run "$msfam" family-graph --families "$dir/fam4.h5" --shear "$dir/traj4.h5" -o "$dir/fg4.h5"
for f in graphml edges; do
  run "$msfam" export --map "$dir/map.h5" --format $f -o "$dir/map.$f"
  run "$msfam" export --family-graph "$dir/fg4.h5" --format $f -o "$dir/fg.$f"
done
fail=0
PYTHONPATH="$root/python" $py "$here/check_graph.py" "$dir/map.h5" "$dir/map.graphml" "$dir/map.edges" \
  "$dir/fg4.h5" "$dir/fg.graphml" "$dir/fg.edges" || fail=1
bad() {
  "$msfam" export "$@" -o "$dir/bad.out" 2>"$dir/err"; local rc=$?
  if [ $rc -ne 2 ] || [ -e "$dir/bad.out" ]; then echo "FAIL export $* exited $rc: $(cat "$dir/err")"; fail=1
  else echo "ok   export $* -> 2: $(cat "$dir/err")"; fi
}
bad --map "$dir/cat.h5" --format graphml
bad --family-graph "$dir/map.h5" --format edges
bad --map "$dir/map.h5" --format extxyz
bad --map "$dir/none.h5" --format graphml
bad --map "$dir/map.h5" --catalog "$dir/cat.h5" --index 0 --format graphml
[ $fail -eq 0 ] && echo "ok   graph export"
exit $fail
