#!/usr/bin/env bash
# Command-line behaviour of `msfam enumerate`/`merge`/`explore` (and `families`' input checks): usage errors exit 2 with one line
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
expect_usage_error "saturation target" bench saturation --n 8 --seeds 1
expect_usage_error "saturation seeds"  bench saturation --n 4 --seeds 0
expect_usage_error "saturation proto"  bench saturation --n 4 --protocols magic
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

# explore: a 300-trial N = 6 catalog (18 / 55) is completed to the published 20 / 68;
# the file is a catalog (stage explore) that explore continues (round numbers go on)
# and merge refuses; bad options are usage errors.
expect_usage_error "explore missing"  explore --catalog "$dir/missing.h5" -o "$dir/e.h5"
expect_usage_error "explore kicks"    explore --catalog "$dir/good.h5" --kicks 0 -o "$dir/e.h5"
expect_usage_error "explore protocol" explore --catalog "$dir/good.h5" --protocol magic -o "$dir/e.h5"
if ls "$dir"/e.h5* >/dev/null 2>&1; then echo "FAIL: explore usage errors left files"; fail=1; fi
"$msfam" enumerate --n 6 --trials 300 --threads 2 -o "$dir/c6.h5" >/dev/null 2>&1
"$msfam" explore --catalog "$dir/c6.h5" --threads 2 --until-complete 1e-3 -o "$dir/e6.h5" --json >"$dir/e6.json" 2>/dev/null || { echo "FAIL explore run"; fail=1; }
"$msfam" explore --catalog "$dir/e6.h5" --threads 2 --max-rounds 1 -o "$dir/e6b.h5" --json >"$dir/e6b.json" 2>/dev/null || { echo "FAIL explore continued"; fail=1; }
if /usr/bin/python3 - "$dir/e6.json" "$dir/e6b.json" "$dir/e6b.h5" <<'PY'
import json, sys, h5py
a, b = (json.load(open(f)) for f in sys.argv[1:3])
f = h5py.File(sys.argv[3])
ok = ((a["distinct"], a["distinct_polarized"]) == (20, 68) and a["explore"]["closed"]
      and (a["explore"]["classes_before"], a["explore"]["states_before"]) == (18, 55)
      and a["trials"] == 300 and a["ms_packings"] == 300
      and (b["distinct"], b["distinct_polarized"]) == (20, 68)
      and [r["round"] for r in b["explore"]["rounds"]] == [r["round"] for r in a["explore"]["rounds"]] + [len(a["explore"]["rounds"])]
      and f.attrs["stage"] == "explore" and int(f["packings/count"][()].sum()) == 300
      and all((f["packings/count"][()] > 0) == (f["packings/found_by"][()] == 0))
      and all((f["packings/first_trial"][()] == -1) == (f["packings/found_by"][()] != 0)))
sys.exit(0 if ok else 1)
PY
then echo "ok   explore: 18/55 -> 20/68, continued, counts are the trials'"
else echo "FAIL explore: summary or file wrong"; cat "$dir/e6.json"; fail=1; fi
expect_usage_error "merge explored"   merge "$dir/e6.h5" -o "$dir/m.h5"
# The file is rewritten after every round: a killed exploration keeps its finished rounds.
"$msfam" explore --catalog "$dir/c6.h5" --threads 1 --until-complete 1e-7 -o "$dir/killed_e.h5" >/dev/null 2>&1 &
pid=$!
sleep 3
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
if /usr/bin/python3 -c '
import sys, h5py
f = h5py.File(sys.argv[1])
sys.exit(0 if f.attrs["stage"] == "explore" and len(f["explore/round"][()]) >= 1 and f.attrs["explore_closed"] == 0 else 1)' "$dir/killed_e.h5" 2>/dev/null
then echo "ok   killed exploration kept its finished rounds"
else echo "FAIL: killed exploration left no readable file"; fail=1; fi

# bench saturation stops at the first trial that completes the published N = 4 catalog
# (3 classes, 6 states): enumerate with the same seed has 3/6 after that many trials
# and fewer after one trial less, and its /trials/evaluations sum to the bench's count.
"$msfam" bench saturation --n 4 --seeds 2 --first-seed 5 --protocols fast-adaptive --json >"$dir/sat.json" 2>/dev/null || { echo "FAIL bench saturation run"; fail=1; }
while read -r seed trials evaluations; do
  "$msfam" enumerate --n 4 --trials "$trials" --seed "$seed" --protocol fast-adaptive --threads 1 -o "$dir/s.h5" --json >"$dir/s.json" 2>/dev/null
  "$msfam" enumerate --n 4 --trials $((trials - 1)) --seed "$seed" --protocol fast-adaptive --threads 1 -o "$dir/s1.h5" --json >"$dir/s1.json" 2>/dev/null
  if /usr/bin/python3 - "$dir/s.json" "$dir/s1.json" "$dir/s.h5" "$evaluations" <<'PY'
import json, sys, h5py
full, short = (json.load(open(f)) for f in sys.argv[1:3])
evaluations = int(h5py.File(sys.argv[3])["trials/evaluations"][()].sum())
sys.exit(0 if (full["distinct"], full["distinct_polarized"]) == (3, 6) and
         (short["distinct"], short["distinct_polarized"]) != (3, 6) and evaluations == int(sys.argv[4]) else 1)
PY
  then echo "ok   saturation seed $seed: 3/6 first complete after $trials trials"
  else echo "FAIL saturation seed $seed: enumerate disagrees with $trials trials"; fail=1; fi
done < <(/usr/bin/python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
rows = d["rows"][0]["per_seed"]
assert len(rows) == 2 and all(r["reached"] and (r["classes"], r["states"]) == (3, 6) for r in rows), rows
for r in rows: print(r["seed"], r["trials"], r["evaluations"])' "$dir/sat.json" || { echo "FAIL: saturation JSON"; fail=1; })
# Seeds run in parallel with --threads 2 take the same trials.
"$msfam" bench saturation --n 4 --seeds 2 --first-seed 5 --protocols fast-adaptive --threads 2 --json >"$dir/sat2.json" 2>/dev/null
if /usr/bin/python3 -c '
import json, sys
a, b = (json.load(open(f))["rows"][0]["per_seed"] for f in sys.argv[1:3])
sys.exit(0 if [(r["seed"], r["trials"]) for r in a] == [(r["seed"], r["trials"]) for r in b] else 1)' "$dir/sat.json" "$dir/sat2.json"
then echo "ok   saturation: same trials with --threads 2"
else echo "FAIL saturation: --threads 2 changed the trials"; fail=1; fi
# With exploration interleaved (--explore-every) every seed still completes, kicks are
# counted, and --threads 2 gives the same trials and kicks.
for threads in 1 2; do
  "$msfam" bench saturation --n 6 --seeds 2 --explore-every 100 --kicks 5 --threads $threads --json >"$dir/satx$threads.json" 2>/dev/null || { echo "FAIL bench saturation --explore-every"; fail=1; }
done
if /usr/bin/python3 -c '
import json, sys
a, b = (json.load(open(f))["rows"][0]["per_seed"] for f in sys.argv[1:3])
key = lambda rows: [(r["seed"], r["trials"], r["kicks"], r["evaluations"]) for r in rows]
sys.exit(0 if all(r["reached"] and r["kicks"] > 0 and (r["classes"], r["states"]) == (20, 68) for r in a) and key(a) == key(b) else 1)' "$dir/satx1.json" "$dir/satx2.json"
then echo "ok   saturation with exploration: complete, kicks counted, same for --threads 2"
else echo "FAIL saturation with exploration"; cat "$dir/satx1.json"; fail=1; fi
exit $fail
