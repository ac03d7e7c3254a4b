#!/usr/bin/env bash
# Strong scaling of the MPI runs (docs/methods.md §12) at 1 and 2 ranks on this machine:
# `msfam enumerate` (N = 10, 10,000 trials) and `msfam transitions` (the map of a
# 200-trial N = 10 catalog, 156 states), each REPEATS times, serial (--threads 1) and
# mpirun -np 2 (--threads 1 per rank). Prints one line per run: wall seconds, CPU
# seconds (user + sys of the run and its children), the 1-minute load average before
# and after, and the bytes every rank sent/received (the --json summary's `mpi`).
# Usage: bench/mpi/scaling.sh MSFAM [REPEATS=2] [WORKDIR]
set -eu
here="$(dirname "$(realpath "$0")")"
msfam="$(realpath "$1")"; repeats="${2:-2}"; dir="${3:-$(mktemp -d)}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$dir"
"$msfam" enumerate --n 10 --trials 200 --threads 2 -o cat10.h5 >/dev/null
load() { cut -d' ' -f1 /proc/loadavg; }
measure() {  # measure LABEL COMMAND...: one line of figures
  local label="$1"; shift
  local before; before=$(load)
  /usr/bin/time -f "%e %U %S" -o time.txt "$@" >run.json
  local t; read -r wall user sys <time.txt
  local traffic; traffic=$(/usr/bin/python3 -c "import json,sys; m=json.load(open('run.json')).get('mpi'); print('-' if not m else ' '.join(f\"r{t['rank']}:cpu={t['cpu_seconds']:.2f}s,sent={t['bytes_sent']},recv={t['bytes_received']}\" for t in m['traffic']) + f\" rounds={m['rounds']}\")")
  echo "$label wall=${wall}s cpu=$(echo "$user + $sys" | bc)s load=${before}->$(load) $traffic"
}
for rep in $(seq "$repeats"); do
  measure "enumerate np=1 rep=$rep" "$msfam" enumerate --n 10 --trials 10000 --threads 1 -o e1.h5 --json
  measure "enumerate np=2 rep=$rep" mpirun -np 2 "$msfam" enumerate --n 10 --trials 10000 --threads 1 -o e2.h5 --json
  measure "transitions np=1 rep=$rep" "$msfam" transitions --catalog cat10.h5 --threads 1 -o t1.h5 --json
  measure "transitions np=2 rep=$rep" mpirun -np 2 "$msfam" transitions --catalog cat10.h5 --threads 1 -o t2.h5 --json
done
/usr/bin/python3 "$here/../../tests/tools/check_same_h5.py" e1.h5 e2.h5 | sed 's/^/enumerate np=2 vs np=1: /'
/usr/bin/python3 "$here/../../tests/tools/check_same_h5.py" t1.h5 t2.h5 --skip paths/seconds | sed 's/^/transitions np=2 vs np=1: /'
