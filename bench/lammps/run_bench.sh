#!/bin/bash
# Side-by-side: msfam against LAMMPS's own minimizer on the same machine in the same run
# (issue 7; not in CI). Needs the Debian package `lammps` (lmp), a bench-only tool, so not
# in tools/install-deps.sh: apt-get install -y lammps.
#
# usage: bench/lammps/run_bench.sh MSFAM [LAMMPS_TRIALS_N6] [LAMMPS_TRIALS_N32] [CPU_CAP_S]
# Prints one JSON object per line: LAMMPS rows (CPU seconds per packing that reached the
# window, user+sys of the lmp process), msfam rows (`msfam bench protocols`, thread CPU per
# MS packing), and the ratios.
set -euo pipefail
MSFAM=${1:?usage: run_bench.sh MSFAM [trials6] [trials32] [cap_s]}
T6=${2:-3}
T32=${3:-1}
CAP=${4:-600}
HERE=$(cd "$(dirname "$0")" && pwd)
command -v lmp >/dev/null || { echo "run_bench.sh: lmp not found (apt-get install -y lammps)" >&2; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cp "$HERE/in.reference" "$WORK/"
cd "$WORK"
echo "{\"date\": \"$(date -u +%FT%TZ)\", \"load_average\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"lammps\": \"$(lmp -h | head -2 | tail -1 | tr -d '\"')\"}"
for spec in "6 $T6" "32 $T32"; do
  set -- $spec
  n=$1 t=$2
  start=$(date +%s.%N)
  rc=0
  /usr/bin/time -o time.txt -f "%U %S" timeout "$CAP" lmp -in in.reference -var N "$n" -var seed 1 \
      -var trials "$t" -log none -echo none -nocite > screen.txt 2>&1 || rc=$?
  cpu=$(awk '{print $1 + $2}' time.txt | tail -1)
  done_n=$(grep -c '^RESULT' screen.txt || true)
  inwin=$(awk '/^RESULT/ && $4 > 1e-16 && $4 < 2e-16' screen.txt | wc -l)
  mins=$(awk '/^RESULT/ {s += $5} END {print s + 0}' screen.txt)
  per=$(python3 -c "print(($cpu) / max($inwin, 1))")
  echo "{\"code\": \"lammps\", \"n\": $n, \"trials_asked\": $t, \"trials_done\": $done_n, \"in_window\": $inwin, \"minimizations\": $mins, \"cpu_seconds\": $cpu, \"cpu_seconds_per_packing\": $per, \"timed_out\": $([ $rc = 124 ] && echo true || echo false)}"
done
"$MSFAM" bench protocols --n 6,32 --protocols reference,fast --trials 200 --seconds 60 --json
