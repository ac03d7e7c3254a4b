#!/usr/bin/env bash
# Slices, checkpoints and resume of `msfam transitions` (docs/methods.md §5.2):
#  - 3 slices (--state-range) merged by `msfam merge`, given out of order, equal the whole
#    run dataset for dataset, bit for bit (except /paths/seconds, the wall time of each
#    path; attributes except seconds and command_line), on the N = 6 test catalog and on a
#    small catalog whose maps lead to a state not in it (found by several slices: merge
#    must number it as the whole run does), with and without --no-follow-new;
#  - a slice whose follow-up path no longer matches is sheared by merge itself, same file;
#  - a run killed with SIGKILL after a checkpoint, then --resume'd, equals the whole run;
#  - merge of overlapping, gapped or inconsistent slices, and --resume with other
#    parameters, are refused with exit 2 and one line.
# Needs Debian's python3 with h5py.
set -u
msfam="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
py=/usr/bin/python3
source "$(dirname "$0")/cli_lib.sh"

same_maps() {  # same_maps A B: every dataset bit-identical except /paths/seconds
  $py - "$1" "$2" <<'PY'
import sys, h5py
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
def datasets(f):
    names = []
    f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    return sorted(names)
bad = [] if datasets(a) == datasets(b) else ['(dataset lists differ)']
for n in datasets(a):
    if n == 'paths/seconds' or n not in b: continue
    x, y = a[n][()], b[n][()]
    if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes(): bad.append(n)
for k in sorted(set(a.attrs) | set(b.attrs)):
    if k in ('seconds', 'command_line'): continue
    if k not in a.attrs or k not in b.attrs or a.attrs[k] != b.attrs[k]: bad.append('@' + k)
if len(a['paths/start']) == 0: bad.append('(no paths)')
print(' '.join(bad)); sys.exit(1 if bad else 0)
PY
}
json_field() { $py -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
run() { "$msfam" "$@" 2>"$dir/stderr" || { echo "FAIL: msfam $*: $(tail -1 "$dir/stderr")"; fail=1; }; }

# The N = 6 catalog of the other command-line tests (300 trials: 55 states).
"$msfam" enumerate --n 6 --trials 300 --threads 2 -o "$dir/cat.h5" >/dev/null 2>&1 || { echo "FAIL enumerate"; exit 1; }
run transitions --catalog "$dir/cat.h5" --threads 2 -o "$dir/whole.h5" --json >"$dir/whole.json"
C=$(json_field "$dir/whole.json" states)
a=$((C / 3)); b=$((2 * C / 3))

# --- sliced + merged equals the whole
slices_and_merge() {  # slices_and_merge CATALOG TAG EXTRA-ARGS...: 3 slices, merged out of order
  local cat="$1" tag="$2"; shift 2
  local n; n=$($py -c "import h5py, sys; print(len(h5py.File(sys.argv[1])['packings/phi_j']))" "$cat")
  local p=$((n / 3)) q=$((2 * n / 3))
  run transitions --catalog "$cat" --threads 2 "$@" -o "$dir/$tag.whole.h5" --json >"$dir/$tag.whole.json"
  run transitions --catalog "$cat" --threads 2 "$@" --state-range "0:$p" -o "$dir/$tag.s1.h5" --json >"$dir/$tag.s1.json"
  run transitions --catalog "$cat" --threads 1 "$@" --state-range "$p:$q" -o "$dir/$tag.s2.h5" --json >"$dir/$tag.s2.json"
  run transitions --catalog "$cat" --threads 2 "$@" --state-range "$q:$n" -o "$dir/$tag.s3.h5" --json >"$dir/$tag.s3.json"
  run merge "$dir/$tag.s3.h5" "$dir/$tag.s1.h5" "$dir/$tag.s2.h5" --threads 2 -o "$dir/$tag.merged.h5" --json >"$dir/$tag.merged.json"
}
slices_and_merge "$dir/cat.h5" n6
if diffs=$(same_maps "$dir/n6.whole.h5" "$dir/n6.merged.h5") && [ "$(json_field "$dir/n6.merged.json" merged_slices)" = 3 ] &&
   [ "$(json_field "$dir/n6.s2.json" slice)" = True ] && [ "$(json_field "$dir/n6.whole.json" slice)" = False ]; then
  echo "ok   N = 6, $C states: 3 slices merged equal the whole run"
else
  echo "FAIL N = 6: merged slices differ from the whole run in: $diffs"; fail=1
fi

# A catalog of few trials: its starts reach a state it lacks, from more than one slice.
found=0
for trials in 10 20 40 80; do
  "$msfam" enumerate --n 6 --trials $trials --threads 2 -o "$dir/small.h5" >/dev/null 2>&1
  slices_and_merge "$dir/small.h5" small
  if $py - "$dir"/small.s{1,2,3}.h5 <<'PY'
import sys, h5py
# the whole run's new states must be found by at least two slices each having its own copy
finders = sum(1 for f in sys.argv[1:] if h5py.File(f).attrs['new_states'] > 0)
sys.exit(0 if finders >= 2 else 1)
PY
  then found=1; break; fi
done
if [ $found = 0 ]; then
  echo "FAIL: no small catalog (10..80 trials) whose slices find a new state twice: the renumbering is untested"; fail=1
elif diffs=$(same_maps "$dir/small.whole.h5" "$dir/small.merged.h5") && [ "$(json_field "$dir/small.merged.json" sheared_paths)" = 0 ]; then
  echo "ok   $trials-trial catalog: new states found by several slices, numbered as in the whole run ($(json_field "$dir/small.whole.json" new_states) new)"
else
  echo "FAIL $trials-trial catalog: merged slices differ from the whole run in: ${diffs:-} (sheared by merge: $(json_field "$dir/small.merged.json" sheared_paths))"; fail=1
fi
slices_and_merge "$dir/small.h5" nofollow --no-follow-new
if diffs=$(same_maps "$dir/nofollow.whole.h5" "$dir/nofollow.merged.h5"); then
  echo "ok   --no-follow-new: merged slices equal the whole run"
else
  echo "FAIL --no-follow-new: merged slices differ in: $diffs"; fail=1
fi
# The slice that owns a new state, with that state's follow-up path made unrecognisable
# (its start moved by 1e-9): merge shears the follow-up itself, same file.
if $py - "$dir/small.whole.h5" "$dir"/small.s{1,2,3}.h5 <<'PY'
import sys, h5py
whole = h5py.File(sys.argv[1])
C, owner = whole.attrs['catalog_states'], whole['new_states/found_from'][0]
for name in sys.argv[2:]:
    f = h5py.File(name, 'r+')
    p = __import__('json').loads(f.attrs['parameters'])
    if p['state_begin'] <= owner < p['state_end']:  # this slice's state C is the whole run's
        k = list(f['paths/start'][()]).index(C)
        x = f['path_states/start_positions'][()]
        x[k, 0, 0] += 1e-9
        f['path_states/start_positions'][...] = x
        sys.exit(0)
sys.exit(1)
PY
then
  run merge "$dir"/small.s{1,2,3}.h5 --threads 2 -o "$dir/small.remerged.h5" --json >"$dir/small.remerged.json"
  if diffs=$(same_maps "$dir/small.whole.h5" "$dir/small.remerged.h5") && [ "$(json_field "$dir/small.remerged.json" sheared_paths)" -ge 1 ]; then
    echo "ok   a follow-up path no slice has is sheared by merge ($(json_field "$dir/small.remerged.json" sheared_paths)), same file"
  else
    echo "FAIL merge with a missing follow-up differs in: ${diffs:-} (sheared $(json_field "$dir/small.remerged.json" sheared_paths))"; fail=1
  fi
else
  echo "FAIL: no slice owns the whole run's first new state"; fail=1
fi

# --- merges that must be refused
run transitions --catalog "$dir/cat.h5" --threads 2 --state-range "$((a - 2)):$b" -o "$dir/overlap.h5" >/dev/null
run transitions --catalog "$dir/cat.h5" --threads 2 --state-range "0:$a" --max-step 0.01 -o "$dir/other.h5" >/dev/null
says() { grep -q "$1" "$dir/err" || { echo "FAIL: the message does not say '$1'"; fail=1; }; }
expect_usage_error "merge overlapping slices" merge "$dir/n6.s1.h5" "$dir/overlap.h5" "$dir/n6.s3.h5" -o "$dir/bad.h5"
says "ranges overlap"
expect_usage_error "merge other parameters"   merge "$dir/other.h5" "$dir/n6.s2.h5" "$dir/n6.s3.h5" -o "$dir/bad.h5"
says "other parameters"
expect_usage_error "merge with a gap"         merge "$dir/n6.s1.h5" "$dir/n6.s3.h5" -o "$dir/bad.h5"
expect_usage_error "merge a map and a catalog" merge "$dir/n6.s1.h5" "$dir/cat.h5" -o "$dir/bad.h5"
expect_usage_error "merge other catalog"      merge "$dir"/n6.s{1,2,3}.h5 --catalog "$dir/small.h5" -o "$dir/bad.h5"
"$msfam" orbits --map "$dir/n6.s2.h5" >/dev/null 2>"$dir/err"
if [ $? -ne 0 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "slice of a map" "$dir/err"; then
  echo "ok   orbits refuses a slice: $(cat "$dir/err")"
else echo "FAIL orbits on a slice: $(cat "$dir/err")"; fail=1; fi
"$msfam" orbits --map "$dir/n6.merged.h5" >/dev/null 2>&1 || { echo "FAIL orbits cannot read the merged map"; fail=1; }
expect_usage_error "bad state range"          transitions --catalog "$dir/cat.h5" --state-range 5:3 -o "$dir/bad.h5"
expect_usage_error "state range past the end" transitions --catalog "$dir/cat.h5" --state-range "0:$((C + 1))" -o "$dir/bad.h5"
expect_usage_error "negative checkpoint"      transitions --catalog "$dir/cat.h5" --checkpoint-every -1 -o "$dir/bad.h5"
if ls "$dir"/bad.h5* >/dev/null 2>&1; then echo "FAIL: refused runs left files"; fail=1; fi

# --- a killed run resumed equals the whole run
ck="$dir/killed.h5.checkpoint.h5"
"$msfam" transitions --catalog "$dir/cat.h5" --threads 1 --checkpoint-every 0 -o "$dir/killed.h5" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1000); do [ -f "$ck" ] && break; sleep 0.01; done
sleep 0.1
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
stored=$($py -c "import h5py, sys; print(len(h5py.File(sys.argv[1])['paths/start']))" "$ck" 2>/dev/null || echo 0)
if [ -f "$dir/killed.h5" ] || [ "$stored" -lt 1 ] || [ "$stored" -ge "$C" ]; then
  echo "FAIL kill: not killed partway after a checkpoint (output exists: $([ -f "$dir/killed.h5" ] && echo yes || echo no), checkpoint paths: $stored of $C)"; fail=1
fi
cp "$ck" "$dir/kept_checkpoint.h5" 2>/dev/null
run transitions --catalog "$dir/cat.h5" --threads 2 --checkpoint-every 0 --resume -o "$dir/killed.h5" --json >"$dir/resumed.json"
if diffs=$(same_maps "$dir/whole.h5" "$dir/killed.h5") && [ "$(json_field "$dir/resumed.json" resumed)" = True ] &&
   [ "$(json_field "$dir/resumed.json" restored_paths)" -ge "$stored" ] && [ ! -f "$ck" ]; then
  echo "ok   killed after $stored of $C paths, resumed: equals the whole run (checkpoint removed)"
else
  echo "FAIL resumed run differs from the whole run in: ${diffs:-} ($(cat "$dir/resumed.json"))"; fail=1
fi
# --resume of a finished map takes every path from it and shears nothing.
run transitions --catalog "$dir/cat.h5" --threads 2 --resume -o "$dir/killed.h5" --json >"$dir/again.json"
if diffs=$(same_maps "$dir/whole.h5" "$dir/killed.h5") && [ "$(json_field "$dir/again.json" sheared_paths)" = 0 ]; then
  echo "ok   --resume of a finished map: nothing sheared, same file"
else
  echo "FAIL --resume of a finished map: differs in ${diffs:-} ($(cat "$dir/again.json"))"; fail=1
fi
expect_usage_error "resume a map of other parameters" transitions --catalog "$dir/cat.h5" --max-step 0.01 --resume -o "$dir/killed.h5"
cp "$dir/kept_checkpoint.h5" "$ck"
expect_usage_error "resume other parameters" transitions --catalog "$dir/cat.h5" --max-step 0.01 --resume -o "$dir/killed.h5"
says "other parameters"
expect_usage_error "resume other state range" transitions --catalog "$dir/cat.h5" --state-range "0:$a" --resume -o "$dir/killed.h5"
exit $fail
