#!/usr/bin/env bash
# The Python package (python/msfam): an N = 6 catalog, its transition map and orbit report
# written by the binary read back with msfam.load (PYTHONPATH=python), counts and the
# orbit table equal to what the binary printed with --json (a short shear trajectory and
# an N = 4 family map too); contacts decoded per state
# touch (r = σ) at the jamming point; `pip install ./python` works offline.
source "$(dirname "$0")/setup.sh"
"$msfam" enumerate --n 6 --trials 3000 --seed 1 --threads 2 --json -o "$dir/cat.h5" >"$dir/cat.json" 2>/dev/null \
  || { echo "FAIL enumerate"; exit 1; }
"$msfam" transitions --catalog "$dir/cat.h5" --threads 2 --json -o "$dir/map.h5" >"$dir/map.json" 2>/dev/null \
  || { echo "FAIL transitions"; exit 1; }
"$msfam" orbits --map "$dir/map.h5" --json -o "$dir/orb.h5" >"$dir/orb.json" 2>/dev/null \
  || { echo "FAIL orbits"; exit 1; }
"$msfam" shear --in "$dir/cat.h5" --index 0 --gamma-max 0.2 --dgamma 0.01 --threads 1 --json -o "$dir/traj.h5" \
  >"$dir/traj.json" 2>/dev/null || { echo "FAIL shear"; exit 1; }
"$msfam" families --n 4 --gamma-range 0:0.1 --dgamma 0.05 --seed 1 --threads 2 --json -o "$dir/fam.h5" \
  >"$dir/fam.json" 2>/dev/null || { echo "FAIL families"; exit 1; }
PYTHONPATH="$root/python" $py "$here/check_python.py" "$dir" || exit 1
# Provenance: every file names the commit it was built from (msfam_git_describe), and
# that commit exists in this repository (git describe's hash, with or without -dirty).
if git -C "$root" rev-parse --git-dir >/dev/null 2>&1; then
  for f in cat map orb traj fam; do
    d=$(PYTHONPATH="$root/python" $py -c 'import msfam, sys; print(msfam.load(sys.argv[1]).provenance.git_describe)' "$dir/$f.h5")
    hash=$(echo "$d" | sed -E 's/-dirty$//; s/^.*-g([0-9a-f]+)$/\1/')
    if [ -z "$d" ] || [ "$d" = unknown ] || ! git -C "$root" cat-file -e "$hash^{commit}" 2>/dev/null; then
      echo "FAIL $f.h5: msfam_git_describe '$d' names no commit of this repository"; exit 1
    fi
  done
  echo "ok   msfam_git_describe = $d in every file"
  "$msfam" --version | grep -q "($d)" || { echo "FAIL msfam --version: $("$msfam" --version)"; exit 1; }
fi
# pip install from the folder, offline, with Debian's setuptools (no build isolation).
if $py -m pip --version >/dev/null 2>&1; then
  cp -r "$root/python" "$dir/src"   # build in a copy: no build/ or egg-info in the tree
  if $py -m pip install --quiet --no-index --no-build-isolation --no-deps --target "$dir/site" "$dir/src" \
      >"$dir/pip.log" 2>&1 \
     && (cd "$dir" && PYTHONPATH="$dir/site" $py -c 'import msfam, sys; m = msfam.load(sys.argv[1]); assert m.distinct_polarized == len(m.states); print("ok   pip install ./python:", msfam.__file__)' "$dir/cat.h5"); then :
  else echo "FAIL pip install"; cat "$dir/pip.log"; exit 1; fi
else
  echo "skip pip install (no pip)"
fi
# tools/draw_packing.py (reads through the package): one PNG of state 0.
if $py "$root/tools/draw_packing.py" "$dir/cat.h5" --index 0 -o "$dir/s0.png" 2>"$dir/draw.err" \
   && [ "$(head -c 4 "$dir/s0.png" | tail -c 3)" = "PNG" ]; then echo "ok   draw_packing.py wrote a PNG"
else echo "FAIL draw_packing.py"; cat "$dir/draw.err"; exit 1; fi
