#!/usr/bin/env bash
# MPI runs of msfam (tools/mpi/, docs/methods.md §14): `mpirun -np K msfam enumerate` and
# `msfam transitions` write the serial run's file, every dataset bit for bit (except the
# timing dataset /paths/seconds and the attributes seconds and command_line), for K = 1, 2
# and 3 (oversubscribed) at N = 6 and N = 8, with new states followed up, with noise, with
# --threads 1 and 2, and with more ranks than work items; a rank that fails (bad input on
# one rank of an MPMD launch, other parameters on one rank, an unwritable output at the
# root) or is killed makes the job exit non-zero, with one line naming the rank, and
# leaves no output; a killed job's checkpoint resumes under mpirun to the serial map. Skipped (exit 77) when msfam was built without MPI or mpirun is missing.
# Usage: test_mpi_cli.sh MSFAM MPIRUN BUILT_WITH_MPI(ON|OFF)
set -u
msfam="$1"
mpirun="$2"
if [ "${3:-OFF}" != ON ] && [ "${3:-OFF}" != TRUE ] && [ "${3:-OFF}" != 1 ]; then
  echo "skipped: msfam was built without MPI (install libopenmpi-dev, tools/install-deps.sh)"; exit 77
fi
if ! command -v "$mpirun" >/dev/null 2>&1; then
  echo "skipped: mpirun not found (install openmpi-bin, tools/install-deps.sh)"; exit 77
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
py=/usr/bin/python3
same="$py $(dirname "$0")/check_same_h5.py"
# Root may run mpirun only when told so; 3 ranks on 2 cores need --oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { local np="$1"; shift; "$mpirun" -np "$np" --oversubscribe "$msfam" "$@"; }
json_field() { $py -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
serial() { "$msfam" "$@" 2>"$dir/stderr" >/dev/null || { echo "FAIL serial msfam $*: $(tail -1 "$dir/stderr")"; fail=1; }; }

# compare TAG SERIAL-ARGS...: the serial run (--threads 2) against mpirun -np 1, 2, 3
# (--threads 1, and -np 2 also with --threads 2); -o is appended.
compare() {
  local tag="$1" skip="$2"; shift 2
  serial "$@" --threads 2 -o "$dir/$tag.serial.h5"
  for run in "1 1" "2 1" "2 2" "3 1"; do
    set -- "$@"
    local np=${run% *} threads=${run#* }
    local out="$dir/$tag.np$np.t$threads.h5"
    if ! mpi "$np" "$@" --threads "$threads" -o "$out" >"$dir/mpi.out" 2>"$dir/mpi.err"; then
      echo "FAIL $tag: mpirun -np $np exited non-zero: $(grep 'msfam: error' "$dir/mpi.err" | head -1)"; fail=1; continue
    fi
    if diffs=$($same "$dir/$tag.serial.h5" "$out" $skip); then
      echo "ok   $tag: mpirun -np $np --threads $threads = serial ($diffs)"
    else
      echo "FAIL $tag: mpirun -np $np --threads $threads differs from the serial run in: $diffs"; fail=1
    fi
  done
}

for n in 6 8; do
  trials=$([ $n = 6 ] && echo 200 || echo 60)
  compare "enumerate-n$n" "" enumerate --n $n --trials $trials --seed 3
  # A catalog of few trials, so that the maps reach states it lacks (followed up).
  serial enumerate --n $n --trials $([ $n = 6 ] && echo 20 || echo 12) --threads 2 -o "$dir/small$n.h5"
  compare "transitions-n$n" "--skip paths/seconds" transitions --catalog "$dir/small$n.h5"
  news=$($py -c "import h5py, sys; print(h5py.File(sys.argv[1]).attrs['new_states'])" "$dir/transitions-n$n.serial.h5")
  if [ "$news" -gt 0 ]; then echo "ok   N = $n: the map follows $news new states"; else
    echo "FAIL N = $n: the test catalog's map finds no new state (the follow-up is untested)"; fail=1; fi
done
# The noise stream of a path is (seed, state·2^32 + repeat): ranks must shear with it.
compare "transitions-noisy" "--skip paths/seconds" transitions --catalog "$dir/small6.h5" --noise 1e-3 --repeats 2 --stepping --dgamma 0.01

# --- more ranks than work items: idle ranks
serial enumerate --n 6 --trials 2 --threads 1 -o "$dir/two.serial.h5"
if mpi 3 enumerate --n 6 --trials 2 --threads 1 -o "$dir/two.np3.h5" >/dev/null 2>"$dir/err" &&
   diffs=$($same "$dir/two.serial.h5" "$dir/two.np3.h5"); then
  echo "ok   enumerate: 2 trials over 3 ranks = serial"
else echo "FAIL enumerate: 2 trials over 3 ranks: ${diffs:-$(tail -1 "$dir/err")}"; fail=1; fi
serial enumerate --n 4 --trials 3 --threads 1 -o "$dir/tiny.h5"
serial transitions --catalog "$dir/tiny.h5" --threads 1 --no-follow-new -o "$dir/tiny.serial.h5"
if mpi 3 transitions --catalog "$dir/tiny.h5" --threads 1 --no-follow-new -o "$dir/tiny.np3.h5" >/dev/null 2>"$dir/err" &&
   diffs=$($same "$dir/tiny.serial.h5" "$dir/tiny.np3.h5" --skip paths/seconds); then
  echo "ok   transitions: $($py -c "import h5py,sys; print(h5py.File(sys.argv[1]).attrs['distinct_polarized'])" "$dir/tiny.h5") states over 3 ranks = serial"
else echo "FAIL transitions: a tiny catalog over 3 ranks: ${diffs:-$(tail -1 "$dir/err")}"; fail=1; fi

# --- failures: exit code, one line naming the rank, no output
# expect_failure WHAT CODE PATTERN OUTPUT MPIRUN-ARGS...
expect_failure() {
  local what="$1" code="$2" pattern="$3" output="$4"; shift 4
  "$mpirun" --oversubscribe "$@" >"$dir/out" 2>"$dir/err"
  local rc=$? lines
  lines=$(grep -c '^msfam: error' "$dir/err")
  if [ "$rc" -ne "$code" ] || [ "$lines" -ne 1 ] || ! grep -q "^msfam: error: .*$pattern" "$dir/err"; then
    echo "FAIL $what: exit $rc (want $code), $lines msfam error lines (want 1 matching '$pattern'):"; cat "$dir/err"; fail=1
  elif [ -n "$output" ] && ls "$output"* >/dev/null 2>&1; then
    echo "FAIL $what: left $(ls "$output"*)"; fail=1
  else
    echo "ok   $what: exit $rc, $(grep '^msfam: error' "$dir/err")"
  fi
}
cat6="$dir/small6.h5"
expect_failure "rank 1 cannot read its catalog" 2 "rank 1 of 2: cannot read catalog" "$dir/f1.h5" \
  -np 1 "$msfam" transitions --catalog "$cat6" --threads 1 -o "$dir/f1.h5" : \
  -np 1 "$msfam" transitions --catalog "$dir/missing.h5" --threads 1 -o "$dir/f1.h5"
expect_failure "rank 2 has other parameters" 2 "rank 2 of 3: the transitions parameters differ" "$dir/f2.h5" \
  -np 2 "$msfam" transitions --catalog "$cat6" --threads 1 -o "$dir/f2.h5" : \
  -np 1 "$msfam" transitions --catalog "$cat6" --threads 1 --max-step 0.01 -o "$dir/f2.h5"
expect_failure "rank 1 enumerates with another seed" 2 "rank 1 of 2: the enumeration parameters differ" "$dir/f3.h5" \
  -np 1 "$msfam" enumerate --n 6 --trials 20 --threads 1 -o "$dir/f3.h5" : \
  -np 1 "$msfam" enumerate --n 6 --trials 20 --seed 2 --threads 1 -o "$dir/f3.h5"
# An output the root cannot write is refused before the work (1,000,000 trials would take hours).
expect_failure "unwritable output at the root" 2 "rank 0 of 2: output directory .* is not writable\|rank 0 of 2: output directory .* does not exist" "" \
  -np 1 "$msfam" enumerate --n 6 --trials 1000000 --threads 1 -o "$dir/nodir/out.h5" : \
  -np 1 "$msfam" enumerate --n 6 --trials 1000000 --threads 1 -o "$dir/out.h5"
expect_failure "a stage that is not distributed" 2 "does not run over MPI ranks" "" \
  -np 2 "$msfam" shear --catalog "$cat6" --state 0 -o "$dir/shear.h5"
expect_failure "--until-complete over ranks" 2 "rank 0 of 2: --until-complete .* not distributed" "$dir/f4.h5" \
  -np 2 "$msfam" enumerate --n 6 --until-complete 0.01 --threads 1 -o "$dir/f4.h5"

# A rank killed mid-run (SIGKILL): mpirun ends the job non-zero, no map is left; the root's
# checkpoint (written after every gathered path) lets `--resume` under mpirun finish the
# serial run's map.
cat8="$dir/enumerate-n8.serial.h5"
serial transitions --catalog "$cat8" --threads 2 -o "$dir/map8.serial.h5"
"$mpirun" -np 2 --oversubscribe "$msfam" transitions --catalog "$cat8" --threads 1 --checkpoint-every 0 \
  -o "$dir/killed.h5" >/dev/null 2>"$dir/killed.err" &
launcher=$!
victim=""
for _ in $(seq 100); do  # the rank-1 process of this launcher
  for p in $(pgrep -P $launcher); do
    if tr '\0' '\n' </proc/$p/environ 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then victim=$p; fi
  done
  [ -n "$victim" ] && break
  sleep 0.1
done
if [ -z "$victim" ]; then
  echo "FAIL kill: no rank-1 process of mpirun $launcher found"; fail=1; kill $launcher 2>/dev/null; wait $launcher
else
  # after the first gathered round (a checkpoint exists), before the end
  for _ in $(seq 300); do [ -e "$dir/killed.h5.checkpoint.h5" ] && break; sleep 0.1; done
  kill -KILL "$victim"
  wait $launcher
  rc=$?
  left=$(ls "$dir"/killed.h5 "$dir"/killed.h5.tmp.* 2>/dev/null)
  if [ $rc -ne 0 ] && [ -z "$left" ] && [ -e "$dir/killed.h5.checkpoint.h5" ]; then
    echo "ok   rank 1 killed: mpirun exit $rc, no map or temporary file left, the checkpoint kept"
  else
    echo "FAIL rank 1 killed: mpirun exit $rc, left: ${left:-nothing}, checkpoint: $(ls "$dir"/killed.h5.checkpoint.h5 2>/dev/null)"; fail=1
  fi
  if mpi 2 transitions --catalog "$cat8" --threads 1 --resume -o "$dir/killed.h5" --json >"$dir/resumed.json" 2>"$dir/err" &&
     diffs=$($same "$dir/map8.serial.h5" "$dir/killed.h5" --skip paths/seconds) &&
     [ "$(json_field "$dir/resumed.json" restored_paths)" -gt 0 ]; then
    echo "ok   --resume under mpirun -np 2: the serial map ($(json_field "$dir/resumed.json" restored_paths) paths restored)"
  else
    echo "FAIL --resume under mpirun: ${diffs:-$(tail -1 "$dir/err")} (restored $(json_field "$dir/resumed.json" restored_paths 2>/dev/null))"; fail=1
  fi
fi
exit $fail
