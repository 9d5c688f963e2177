#!/usr/bin/env bash
# check_crash.sh TNM WORK: crash safety. A 6 x 4 tiled synthetic job (synthetic_job.py,
# 2 threads) is killed with SIGKILL at random times (seeded) at least 20 times, each
# run a `tnm run --resume` of the killed one. After every kill each file of the store
# is complete and valid or a temporary file (check_store_files.py: tile and border
# framing and CRCs, every JSON file parses, so manifest.json is never half-written).
# A last --resume finishes the job; the store must then be byte-identical to an
# uninterrupted run's (the manifest holds no times or dates) with no temporary left.
set -euo pipefail
TNM=$1; WORK=$2; HERE=$(cd "$(dirname "$0")" && pwd)
KILLS=${KILLS:-20}
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
python3 "$HERE/synthetic_job.py" . --cols 181 --rows 121 --threads 2
gdal_translate -q -a_srs EPSG:32633 -of GTiff dem.asc dem.tif

start=$(date +%s.%N)
"$TNM" run job.yaml > reference.txt 2>&1
T=$(python3 -c "import time; print(max(0.3, time.time() - $start))")
mv out/job out/reference
echo "uninterrupted run: $T s"

RANDOM=20261214
kills=0; finished=0; runs=0; fresh=1
while [ "$kills" -lt "$KILLS" ]; do
  runs=$((runs + 1))
  if [ "$runs" -gt $((KILLS * 4)) ]; then echo "FAIL: only $kills kills in $runs runs"; exit 1; fi
  delay=$(awk -v r=$RANDOM -v t="$T" 'BEGIN { printf "%.3f", 0.05 + r / 32767.0 * (t - 0.05) }')
  flag=--resume; [ "$fresh" -eq 1 ] && flag=
  fresh=0
  "$TNM" run job.yaml $flag > "run$runs.txt" 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null || true
  rc=0; wait "$pid" 2>/dev/null || rc=$?
  built=$(grep -cE "\[tile [0-9_]+\] [0-9]+ samples" "run$runs.txt" || true)
  printf "run %2d%9s: kill after %s s, exit %3s, %2d tiles built; " "$runs" "$flag" "$delay" "$rc" "$built"
  python3 "$HERE/check_store_files.py" out/job
  if [ "$rc" -eq 137 ]; then
    kills=$((kills + 1))
  elif [ "$rc" -eq 0 ]; then
    # Finished before its kill: the chain of killed runs it ends must give the same
    # store as the uninterrupted run. Then start a new chain from an empty store.
    finished=$((finished + 1))
    diff -r out/reference out/job
    rm -rf out/job; fresh=1
  else
    echo "FAIL: run $runs exited $rc"; cat "run$runs.txt"; exit 1
  fi
done
echo "$kills kills; $finished chains of killed runs finished by a resume, each equal to the uninterrupted run"
"$TNM" run job.yaml --resume > last.txt 2>&1 || { cat last.txt; exit 1; }
grep -E "^  tiles " last.txt
python3 "$HERE/check_store_files.py" out/job | tee files.txt
grep -q " 0 temporary" files.txt || { echo "FAIL: temporary files left"; find out/job -name "*.tmp.*"; exit 1; }
[ "$(ls out/job/tiles/*.json | wc -l)" -eq 24 ] || { echo "FAIL: not one record per tile"; exit 1; }
diff -r out/reference out/job
echo "crash checks passed"
