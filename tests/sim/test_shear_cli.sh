#!/usr/bin/env bash
# `msfam shear` / `msfam transitions` from the command line: usage errors exit 2 with one
# line on stderr; a killed `shear` run resumed with --resume gives exactly the file of an
# uninterrupted run (with and without noise); the transition map is the same for 1 and 2
# threads. Needs Debian's python3 with h5py to compare files.
set -u
msfam="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
py=/usr/bin/python3
source "$(dirname "$0")/cli_lib.sh"
"$msfam" enumerate --n 6 --trials 300 --threads 2 -o "$dir/cat.h5" >/dev/null 2>&1 || { echo "FAIL enumerate"; exit 1; }
expect_usage_error "missing catalog"  shear --in "$dir/none.h5" --all -o "$dir/t.h5"
expect_usage_error "index and all"    shear --in "$dir/cat.h5" --all --index 0 -o "$dir/t.h5"
expect_usage_error "index range"      shear --in "$dir/cat.h5" --index 999 -o "$dir/t.h5"
expect_usage_error "bad dgamma"       shear --in "$dir/cat.h5" --index 0 --dgamma 0 -o "$dir/t.h5"
expect_usage_error "negative noise"   shear --in "$dir/cat.h5" --index 0 --noise -1 -o "$dir/t.h5"
expect_usage_error "bad protocol"     shear --in "$dir/cat.h5" --index 0 --protocol magic -o "$dir/t.h5"
expect_usage_error "unwritable"       shear --in "$dir/cat.h5" --index 0 -o /nonexistent/t.h5
expect_usage_error "map bad catalog"  transitions --catalog "$dir/none.h5" -o "$dir/m.h5"
expect_usage_error "map repeats"      transitions --catalog "$dir/cat.h5" --repeats 3 -o "$dir/m.h5"
expect_usage_error "map bad minimizer" transitions --catalog "$dir/cat.h5" --minimizer magic -o "$dir/m.h5"
if ls "$dir"/t.h5* "$dir"/m.h5* >/dev/null 2>&1; then echo "FAIL: usage errors left files"; fail=1; fi

same_files() {  # every dataset equal (NaN = NaN)
  $py - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
bad = []
def visit(name, obj):
    if isinstance(obj, h5py.Dataset):
        x, y = a[name][()], b[name][()] if name in b else None
        if y is None or x.shape != y.shape or not np.array_equal(x, y, equal_nan=True): bad.append(name)
a.visititems(visit)
if a.attrs['complete'] != 1 or b.attrs['complete'] != 1: bad.append('complete')
print(' '.join(bad)); sys.exit(1 if bad else 0)
PY
}
for noise in 0 0.002; do
  rm -f "$dir/full.h5" "$dir/part.h5"
  args=(shear --in "$dir/cat.h5" --index 0 --index 1 --index 2 --gamma-max 2 --noise $noise --seed 5 --frame-stride 25)
  "$msfam" "${args[@]}" --threads 2 -o "$dir/full.h5" >/dev/null 2>&1 || { echo "FAIL full run"; fail=1; }
  "$msfam" "${args[@]}" --threads 2 --checkpoint 20 -o "$dir/part.h5" >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 200); do [ -f "$dir/part.h5" ] && break; sleep 0.02; done
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  killed=$($py -c "import h5py; f=h5py.File('$dir/part.h5'); print(int(f.attrs['complete'] == 0))" 2>/dev/null)
  "$msfam" "${args[@]}" --threads 1 --resume -o "$dir/part.h5" >/dev/null 2>&1 || { echo "FAIL resume"; fail=1; }
  if diffs=$(same_files "$dir/full.h5" "$dir/part.h5"); then
    echo "ok   noise $noise: resumed run (killed mid-run: $killed) equals the uninterrupted one"
  else
    echo "FAIL noise $noise: resumed run differs in: $diffs"; fail=1
  fi
done
expect_usage_error "resume other params" shear --in "$dir/cat.h5" --index 0 --gamma-max 3 --resume -o "$dir/part.h5"

"$msfam" enumerate --n 4 --trials 300 --threads 2 -o "$dir/cat4.h5" >/dev/null 2>&1 || { echo "FAIL enumerate N=4"; fail=1; }
"$msfam" transitions --catalog "$dir/cat4.h5" --threads 1 -o "$dir/m1.h5" --json >"$dir/j1" 2>/dev/null || { echo "FAIL map 1 thread"; fail=1; }
"$msfam" transitions --catalog "$dir/cat4.h5" --threads 2 -o "$dir/m2.h5" --json >"$dir/j2" 2>/dev/null || { echo "FAIL map 2 threads"; fail=1; }
for key in n states new_states seconds map; do
  grep -q "\"$key\"" "$dir/j1" || { echo "FAIL: JSON lacks $key"; fail=1; }
done
if $py - "$dir/m1.h5" "$dir/m2.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
bad = [n for n in ['/map/dest', '/map/phi_j', '/map/transitions/count', '/events/gamma', '/events/type', '/paths/phi_end']
       if not np.array_equal(a[n][()], b[n][()], equal_nan=True)]
print(bad); sys.exit(1 if bad else 0)
PY
then echo "ok   map identical for 1 and 2 threads"; else echo "FAIL map differs between thread counts"; fail=1; fi
"$msfam" orbits --map "$dir/m1.h5" >/dev/null 2>&1 || { echo "FAIL: orbits cannot read the map"; fail=1; }
exit $fail
