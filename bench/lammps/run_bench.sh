#!/bin/bash
# Side by side: msfam against LAMMPS's own minimizers driving the same reference jamming
# protocol (docs/methods.md §2), on the same machine in the same run (not in CI).
# Needs the Debian packages `lammps` and `python3-lammps` (bench-only, so not in
# tools/install-deps.sh): apt-get install -y lammps python3-lammps.
#
# usage: bench/lammps/run_bench.sh MSFAM [TRIALS_N6] [TRIALS_N32] [CPU_CAP_S]
#            [CG_TRIALS_N6] [CG_TRIALS_N32] [CG_CPU_CAP_S] > out.jsonl
# (the cg setting can have its own counts and cap; by default the same as fire)
# Prints one JSON object per line: a header (date, load, LAMMPS version), msfam's
# `bench protocols` (thread CPU per MS packing), per LAMMPS setting and N one summary of
# lammps_jam.py (thread CPU per packing that reached 1e-16 < V/N < 2e-16 at a
# force-converged minimum, and per one of those that is mechanically stable), msfam
# again (to bracket the load), and the ratios. Every LAMMPS trial is capped at CPU_CAP_S
# CPU seconds and every LAMMPS run by `timeout`; one process at a time. MSFAM_TRIALS and
# MSFAM_SECONDS (default 200, 60) bound each msfam row.
set -euo pipefail
MSFAM=${1:?usage: run_bench.sh MSFAM [trials6] [trials32] [cap_s]}
T6=${2:-10}
T32=${3:-3}
CAP=${4:-60}
CG6=${5:-$T6}
CG32=${6:-$T32}
CGCAP=${7:-$CAP}
HERE=$(cd "$(dirname "$0")" && pwd)
PY=/usr/bin/python3
LIB=/usr/lib/x86_64-linux-gnu/liblammps.so.0
[ -e "$LIB" ] || { echo "run_bench.sh: $LIB not found (apt-get install -y lammps python3-lammps)" >&2; exit 2; }
"$PY" -c 'import lammps' 2>/dev/null || { echo "run_bench.sh: python3-lammps missing" >&2; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# Debian ships liblammps.so.0 only (the unversioned name is in liblammps-dev), and the
# Python module dlopens "liblammps.so".
ln -s "$LIB" "$WORK/liblammps.so"
export LD_LIBRARY_PATH="$WORK${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
OUT="$WORK/rows.jsonl"

emit() { echo "$1" | tee -a "$OUT"; }
msfam_rows() {
  local tag=$1
  "$MSFAM" bench protocols --n 6,32 --protocols reference,reference:gn,fast,fast-adaptive,fast-coarse --trials "${MSFAM_TRIALS:-200}" --seconds "${MSFAM_SECONDS:-60}" --json \
    | "$PY" -c "import json,sys; d=json.load(sys.stdin)
for r in d['rows']:
    r['code']='msfam'; r['pass']='$tag'
    r['cpu_seconds_per_ms_packing']=r['cpu_seconds']/r['ms_packings'] if r['ms_packings'] else None
    print(json.dumps(r))" | tee -a "$OUT"
}

emit "{\"date\": \"$(date -u +%FT%TZ)\", \"load_average\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"host_cpus\": $(nproc), \"lammps\": \"$("$PY" -c 'import lammps; l=lammps.lammps(cmdargs=["-log","none","-screen","none"]); print(l.version())')\"}"
msfam_rows before

# LAMMPS settings (README.md): FIRE (tuned, the fastest found) and CG with the forcezero
# line search (the published method; needs the tiny energy offset, README).
declare -A SETTING=(
  [fire]="--min-style fire --dt 0.05 --min-modify 'initialdelay no delaystep 2 dtgrow 1.2'"
  [cg]="--min-style cg --line forcezero --energy-offset 1e-20"
)
for n in 6 32; do
  for s in fire cg; do
    if [ $s = fire ]; then t=$T6; [ "$n" = 32 ] && t=$T32; cap=$CAP
    else t=$CG6; [ "$n" = 32 ] && t=$CG32; cap=$CGCAP; fi
    rc=0
    eval timeout $(( t * cap + 120 )) "$PY" "$HERE/lammps_jam.py" --n "$n" --trials "$t" --seed 1 \
      --cpu-cap "$cap" ${SETTING[$s]} > "$WORK/lmp_${s}_$n.jsonl" 2> "$WORK/lmp_${s}_$n.err" || rc=$?
    if [ $rc -ne 0 ]; then
      emit "{\"code\": \"lammps\", \"setting\": \"$s\", \"n\": $n, \"error\": \"exit $rc\", \"trials_done\": $(grep -c '\"trial\"' "$WORK/lmp_${s}_$n.jsonl" || true)}"
    else
      tail -1 "$WORK/lmp_${s}_$n.jsonl" | "$PY" -c "import json,sys; d=json.load(sys.stdin); d['setting']='$s'; print(json.dumps(d))" | tee -a "$OUT"
    fi
  done
done
msfam_rows after
emit "{\"date_end\": \"$(date -u +%FT%TZ)\", \"load_average\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"}"

# ratios: LAMMPS CPU s per MS packing over msfam's (mean of the two msfam passes)
"$PY" - "$OUT" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
ms = {}
for r in rows:
    if r.get("code") == "msfam" and r.get("cpu_seconds_per_ms_packing"):
        ms.setdefault((r["n"], r["protocol"]), []).append(r["cpu_seconds_per_ms_packing"])
for r in rows:
    if r.get("code") != "lammps" or not r.get("cpu_seconds_per_ms_packing"):
        continue
    for proto in ("reference", "reference:gn", "fast", "fast-adaptive", "fast-coarse"):
        v = ms.get((r["n"], proto))
        if v:
            m = sum(v) / len(v)
            print(json.dumps({"ratio": f"lammps {r['setting']} / msfam {proto}", "n": r["n"],
                              "lammps_cpu_s_per_ms": r["cpu_seconds_per_ms_packing"],
                              "msfam_cpu_s_per_ms": m,
                              "msfam_passes": v,
                              "ratio_value": r["cpu_seconds_per_ms_packing"] / m}))
EOF
