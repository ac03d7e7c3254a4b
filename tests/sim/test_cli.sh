#!/usr/bin/env bash
# Command-line behaviour of `msfam enumerate`/`merge` (and `families`' input checks): usage errors exit 2 with one line
# on stderr and leave no output file; a killed run leaves no half-written file.
set -u
msfam="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
source "$(dirname "$0")/cli_lib.sh"
expect_usage_error "odd N"            enumerate --n 5 --trials 10 -o "$dir/a.h5"
expect_usage_error "N < 2"            enumerate --n 0 --trials 10 -o "$dir/a.h5"
expect_usage_error "negative trials"  enumerate --n 6 --trials -4 -o "$dir/a.h5"
expect_usage_error "unknown protocol" enumerate --n 6 --protocol magic -o "$dir/a.h5"
expect_usage_error "unknown option"   enumerate --n 6 --bogus 1 -o "$dir/a.h5"
expect_usage_error "unwritable dir"   enumerate --n 6 --trials 10 -o /nonexistent/dir/a.h5
expect_usage_error "bad trial range"  enumerate --n 6 --trials 10 --trial-range 5-3 -o "$dir/a.h5"
expect_usage_error "merge non-catalog" merge "$dir/missing.h5" -o "$dir/m.h5"
expect_usage_error "families odd N"   families --n 5 -o "$dir/a.h5"
expect_usage_error "families bad EPS" families --n 4 --until-complete 2 -o "$dir/a.h5"
expect_usage_error "families bad refine" families --n 4 --refine-rounds -1 -o "$dir/a.h5"
expect_usage_error "misspelt protocol" enumerate --n 6 --trials 10 --protocol fast-adaptiv -o "$dir/a.h5"
expect_usage_error "unknown minimizer" enumerate --n 6 --trials 10 --minimizer bfgs -o "$dir/a.h5"
expect_usage_error "bench minimizer"   bench protocols --n 4 --protocols reference:bfgs
expect_usage_error "families unwritable" families --n 4 -o /nonexistent/dir/a.h5
if ls "$dir"/a.h5* >/dev/null 2>&1; then echo "FAIL: usage errors left files"; fail=1; fi

# A killed run leaves nothing under the output name (and no temporary file).
"$msfam" enumerate --n 10 --trials 100000000 --threads 1 -o "$dir/killed.h5" >/dev/null 2>&1 &
pid=$!
sleep 1
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
if ls "$dir"/killed.h5* >/dev/null 2>&1; then echo "FAIL: killed run left a file"; ls "$dir"; fail=1; else echo "ok   killed run left no file"; fi

# A good run writes the file and a JSON summary with the documented keys.
"$msfam" enumerate --n 4 --trials 50 --threads 1 -o "$dir/good.h5" --json >"$dir/json" 2>/dev/null || { echo "FAIL good run"; fail=1; }
for key in n gamma trials ms_packings distinct distinct_polarized seconds protocol seed; do
  grep -q "\"$key\"" "$dir/json" || { echo "FAIL: JSON lacks $key"; fail=1; }
done
[ -f "$dir/good.h5" ] || { echo "FAIL: no output file"; fail=1; }
exit $fail
