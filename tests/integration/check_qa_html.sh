#!/usr/bin/env bash
# check_qa_html.sh WORK: opens WORK/qa_report/report.html (from check_qa.sh) in headless
# Chromium (Debian package chromium; scripts/install-deps.sh installs it). Passes if the
# page renders without any console message (the report has no scripts but its images'
# onerror handlers, which log a missing picture) and the screenshot is not blank
# (gdalinfo -stats). A copy with a picture removed must log one: the check can fail.
# Fails, never skips, when chromium is missing.
set -euo pipefail
WORK=$1
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || { echo "FAIL: $CHROMIUM not found (apt-get install chromium, or scripts/install-deps.sh)"; exit 1; }
cd "$WORK"
[ -f qa_report/report.html ] || { echo "FAIL: no qa_report/report.html (run check_qa.sh first)"; exit 1; }

# shot DIR PNG LOG: screenshot of DIR/report.html into PNG, the browser's log into LOG.
shot() {
  local profile; profile=$(mktemp -d)
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --disable-extensions \
    --user-data-dir="$profile" --enable-logging=stderr --v=0 --hide-scrollbars \
    --screenshot="$2" --window-size=1280,2000 "file://$PWD/$1/report.html" > "$3" 2>&1 || true
  rm -rf "$profile"
  [ -s "$2" ] || { cat "$3"; echo "FAIL: chromium wrote no screenshot $2"; exit 1; }
}

rm -f html_shot.png
shot qa_report html_shot.png html_log.txt
if grep -E "CONSOLE|Uncaught" html_log.txt; then echo "FAIL: console messages while rendering report.html"; exit 1; fi
gdalinfo html_shot.png | grep -q "^Size is 1280, 2000$"
sd=$(gdalinfo -stats html_shot.png | sed -n 's/.*STATISTICS_STDDEV=\([0-9.]*\).*/\1/p' | head -1)
rm -f html_shot.png.aux.xml
python3 -c "import sys; sd=float('${sd:-0}'); print('screenshot stddev', sd); sys.exit(0 if sd > 20 else 1)"

# Negative control: a report with a missing picture logs it to the console.
rm -rf qa_report_missing; cp -r qa_report qa_report_missing; rm qa_report_missing/render_finest.png
shot qa_report_missing missing_shot.png missing_log.txt
grep -q "missing image render_finest.png" missing_log.txt || { cat missing_log.txt; echo "FAIL: a missing image was not logged"; exit 1; }
echo "qa html checks passed"
