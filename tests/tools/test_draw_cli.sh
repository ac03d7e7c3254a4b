#!/usr/bin/env bash
# msfam draw (tools/draw_packing.py): a catalog state as PNG, SVG and PDF, a shear frame,
# a shear event with lost/gained contacts highlighted, a map transition; each image
# checked by tests/tools/check_image.py (size, grey-level variance, colours of the disks,
# the contacts and the highlights present). Bad input exits 2 with one line and writes
# nothing.
source "$(dirname "$0")/setup.sh"
fail=0
check() { $py "$here/check_image.py" "$@" || fail=1; }
# Colours of tools/draw_packing.py: contact red, the small and large species' fills,
# the lost (blue) and gained (green) highlights.
RED=bf0d0d SMALL=8fb8de LARGE=f4a261 LOST=1f5fbf GAINED=1a9e3f
"$msfam" enumerate --n 6 --trials 400 --seed 1 --threads 2 -o "$dir/cat.h5" >/dev/null 2>&1 \
  || { echo "FAIL enumerate"; exit 1; }
"$msfam" shear --in "$dir/cat.h5" --index 0 --gamma-max 0.3 --dgamma 0.01 --frame-stride 1 --threads 1 \
  -o "$dir/traj.h5" >/dev/null 2>&1 || { echo "FAIL shear"; exit 1; }
"$msfam" shear --in "$dir/cat.h5" --index 0 --gamma-max 0.05 --dgamma 0.01 --frame-stride 0 --threads 1 \
  -o "$dir/noframes.h5" >/dev/null 2>&1 || { echo "FAIL shear --frame-stride 0"; exit 1; }
"$msfam" transitions --catalog "$dir/cat.h5" --threads 2 -o "$dir/map.h5" >/dev/null 2>&1 \
  || { echo "FAIL transitions"; exit 1; }
for ext in png svg pdf; do
  if "$msfam" draw --catalog "$dir/cat.h5" --index 0 -o "$dir/s0.$ext"; then
    if [ "$ext" = png ]; then check "$dir/s0.png" --colour $RED --colour $SMALL --colour $LARGE
    else check "$dir/s0.$ext"; fi
  else echo "FAIL draw --catalog -o s0.$ext"; fail=1; fi
done
"$msfam" draw --trajectory "$dir/traj.h5" --frame 5 -o "$dir/f5.png" && check "$dir/f5.png" --colour $RED \
  || { echo "FAIL draw --frame"; fail=1; }
# The first event with contacts lost and gained: both highlights must show.
ev=$($py -c '
import sys; sys.path.insert(0, sys.argv[2]); import msfam
t = msfam.load(sys.argv[1]); e = t.paths[0].events
rows = [k for k in range(len(e["step"])) if e["n_lost"][k] > 0 and e["n_gained"][k] > 0]
print(rows[0] if rows else -1)' "$dir/traj.h5" "$here/../../python")
if [ "$ev" -ge 0 ]; then
  "$msfam" draw --trajectory "$dir/traj.h5" --event "$ev" -o "$dir/ev.png" \
    && check "$dir/ev.png" --colour $RED --colour $LOST --colour $GAINED --min-size 600 300 \
    || { echo "FAIL draw --event $ev"; fail=1; }
else echo "FAIL the trajectory has no event with contacts lost and gained"; fail=1; fi
"$msfam" draw --map "$dir/map.h5" --catalog "$dir/cat.h5" --index 1 -o "$dir/t1.png" \
  && check "$dir/t1.png" --colour $RED --min-size 600 300 || { echo "FAIL draw --map"; fail=1; }
# Bad input: exit 2, one line on stderr, no output file.
bad() {
  local want="$1"; shift
  "$msfam" draw "$@" -o "$dir/bad.png" 2>"$dir/err"; local rc=$?
  if [ $rc -ne 2 ] || [ "$(wc -l <"$dir/err")" -ne 1 ] || ! grep -q -- "$want" "$dir/err" || [ -e "$dir/bad.png" ]; then
    echo "FAIL draw $* exited $rc (want 2, one line with '$want', no file): $(cat "$dir/err")"; fail=1
  else echo "ok   draw $* -> 2: $(cat "$dir/err")"; fi
}
bad "does not exist" --catalog "$dir/none.h5" --index 0
bad "index must be in" --catalog "$dir/cat.h5" --index 100000
bad "not a catalog" --catalog "$dir/map.h5" --index 0
bad "needs --index" --catalog "$dir/cat.h5"
bad "exactly one of" --trajectory "$dir/traj.h5"
bad "frame must be in" --trajectory "$dir/traj.h5" --frame 100000
bad "event must be in" --trajectory "$dir/traj.h5" --event 100000
bad "has no frames" --trajectory "$dir/noframes.h5" --frame 0
echo not-hdf5 >"$dir/junk.h5"
bad "not an msfam file" --catalog "$dir/junk.h5" --index 0
"$msfam" draw --catalog "$dir/cat.h5" --index 0 -o "$dir/s0.jpg" 2>"$dir/err"
[ $? -eq 2 ] && grep -q "png, .svg or .pdf" "$dir/err" || { echo "FAIL -o .jpg not refused: $(cat "$dir/err")"; fail=1; }
[ $fail -eq 0 ] && echo "ok   msfam draw"
exit $fail
