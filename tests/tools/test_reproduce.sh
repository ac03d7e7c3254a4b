#!/usr/bin/env bash
# tools/reproduce.sh --quick end to end, then its report opened in headless Chromium
# (Debian's chromium): every inline image decodes (the page's own count,
# body[data-images-loaded], equals body[data-images] and is at least 8), no console
# errors, the counts table says the catalogs match the published values, and a
# screenshot is written (kept in $MSFAM_REPORT_SCREENSHOT if set).
source "$(dirname "$0")/setup.sh"
bash "$root/tools/reproduce.sh" --quick --msfam "$msfam" --threads 2 -o "$dir/out" >"$dir/log" 2>&1 \
  || { echo "FAIL reproduce.sh"; tail -20 "$dir/log"; exit 1; }
report="$dir/out/report.html"
[ -s "$report" ] || { echo "FAIL no report"; exit 1; }
fail=0
chrome=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chrome" ] || { echo "FAIL chromium is not installed (tools/install-deps.sh)"; exit 1; }
flags=(--headless --no-sandbox --disable-gpu --user-data-dir="$dir/profile" --enable-logging=stderr --v=0)
"$chrome" "${flags[@]}" --virtual-time-budget=10000 --dump-dom "file://$report" >"$dir/dom.html" 2>"$dir/console.log"
total=$(grep -o 'data-images="[0-9]*"' "$dir/dom.html" | head -1 | grep -o '[0-9]*')
loaded=$(grep -o 'data-images-loaded="[0-9]*"' "$dir/dom.html" | head -1 | grep -o '[0-9]*')
if [ -z "$total" ] || [ -z "$loaded" ] || [ "$loaded" != "$total" ] || [ "$total" -lt 8 ]; then
  echo "FAIL images: ${loaded:-none} of ${total:-?} decoded (want all, at least 8)"; fail=1
else echo "ok   report: $loaded of $total images decoded in Chromium"; fi
if grep -E 'CONSOLE.*(Uncaught|Error|error)' "$dir/console.log"; then echo "FAIL console errors"; fail=1
else echo "ok   no console errors"; fi
rows=$(grep -o '<td>yes</td>' "$dir/dom.html" | wc -l)
if grep -q '<td>NO</td>' "$dir/dom.html" || [ "$rows" -lt 3 ]; then
  echo "FAIL counts table: $rows matching rows"; fail=1
else echo "ok   counts table: $rows rows equal to the published values"; fi
shot="${MSFAM_REPORT_SCREENSHOT:-$dir/report.png}"
"$chrome" "${flags[@]}" --window-size=1200,6000 --screenshot="$shot" "file://$report" >/dev/null 2>&1
if /usr/bin/python3 "$here/check_image.py" "$shot" --min-size 1000 5000; then echo "ok   screenshot $shot"
else fail=1; fi
exit $fail
