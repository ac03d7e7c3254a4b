#!/usr/bin/env bash
# msfam export: usage errors (exit 2, one line, no file left), and round trips of every
# format for states at γ = 0.3 (tilt kept) and γ = 0.7 (LAMMPS tilt reduced to −0.3 L),
# read back with ASE, gsd and a LAMMPS data parser (check_export.py), to 1e-12.
source "$(dirname "$0")/setup.sh"
fail=0
source "$here/../sim/cli_lib.sh"

for g in 0.3 0.7; do
  "$msfam" enumerate --n 6 --gamma "$g" --trials 120 --seed 1 --threads 1 -o "$dir/c$g.h5" >/dev/null 2>&1 \
    || { echo "FAIL enumerate gamma $g"; exit 1; }
done
K=$($py -c 'import h5py,sys; print(len(h5py.File(sys.argv[1])["packings/phi_j"]))' "$dir/c0.3.h5")

expect_usage_error "bad format"    export --catalog "$dir/c0.3.h5" --index 0 --format pdb -o "$dir/x.out"
expect_usage_error "index < 0"     export --catalog "$dir/c0.3.h5" --index -1 --format extxyz -o "$dir/x.out"
expect_usage_error "index >= K"    export --catalog "$dir/c0.3.h5" --index "$K" --format extxyz -o "$dir/x.out"
expect_usage_error "no catalog"    export --catalog "$dir/missing.h5" --index 0 --format extxyz -o "$dir/x.out"
expect_usage_error "not HDF5"      export --catalog "$here/check_export.py" --index 0 --format extxyz -o "$dir/x.out"
expect_usage_error "unwritable"    export --catalog "$dir/c0.3.h5" --index 0 --format lammps -o /nonexistent/x.out
expect_usage_error "missing -o"    export --catalog "$dir/c0.3.h5" --index 0 --format lammps
if ls "$dir"/x.out* >/dev/null 2>&1; then echo "FAIL: usage errors left files"; fail=1; fi

for g in 0.3 0.7; do
  for k in 0 3; do
    stem="$dir/s$g-$k"
    for f in extxyz:xyz gsd:gsd lammps:data; do
      "$msfam" export --catalog "$dir/c$g.h5" --index "$k" --format "${f%%:*}" -o "$stem.${f##*:}" --json \
        >"$dir/json" 2>"$dir/err" || { echo "FAIL export ${f%%:*} gamma $g state $k: $(cat "$dir/err")"; fail=1; }
      grep -q '"stage":"export"' "$dir/json" || { echo "FAIL: no JSON summary"; fail=1; }
    done
    $py "$here/check_export.py" "$dir/c$g.h5" "$k" "$stem" || { echo "FAIL round trip gamma $g state $k"; fail=1; }
  done
done
if ls "$dir"/*.tmp.* >/dev/null 2>&1; then echo "FAIL: temporary files left"; ls "$dir"; fail=1; fi

# A failing GSD writer is a one-line runtime error (exit 1) and leaves no file.
MSFAM_EXPORT_GSD=/nonexistent/export_gsd.py "$msfam" export --catalog "$dir/c0.3.h5" --index 0 \
  --format gsd -o "$dir/bad.gsd" >/dev/null 2>"$dir/err"
rc=$?
if [ "$rc" -ne 1 ] || [ "$(wc -l <"$dir/err")" -ne 1 ] || ls "$dir"/bad.gsd* >/dev/null 2>&1; then
  echo "FAIL broken gsd writer: exit $rc"; cat "$dir/err"; fail=1
else echo "ok   broken gsd writer: $(cat "$dir/err")"; fi
exit $fail
