#!/usr/bin/env bash
# check_write_faults.sh TNM WORK: a write that fails fails its tile with a clear message
# and leaves the previous good state: manifest.json unchanged, every file complete, no
# temporary file left; `--resume` after the cause is gone finishes the job, equal to a
# fresh run. Root ignores file permissions, so the faults are made in ways that hold
# for root too:
#  1. a path component that is a regular file (the store's parent): the run stops;
#  2. a directory where a tile file goes (rename fails, EISDIR): that tile fails only;
#  3. a full disk (ENOSPC): a 3 MiB tmpfs filled up when `mount` is allowed, else the
#     store's fault injection (TNM_TEST_FAIL_WRITE=.tnt: every tile write fails half-way
#     with ENOSPC, as on a full disk).
set -euo pipefail
TNM=$1; WORK=$2; HERE=$(cd "$(dirname "$0")" && pwd)
if mountpoint -q "$WORK/mnt" 2>/dev/null; then umount "$WORK/mnt"; fi
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
gen() { python3 "$HERE/synthetic_job.py" . "$@"; gdal_translate -q -a_srs EPSG:32633 -of GTiff dem.asc dem.tif; }
run_expect() {  # run_expect EXIT REGEX LOG ARGS...: tnm exits EXIT, its output matches REGEX
  local want=$1 regex=$2 log=$3; shift 3
  local rc=0; "$TNM" "$@" > "$log" 2>&1 || rc=$?
  if [ "$rc" -ne "$want" ]; then echo "FAIL: $* exited $rc, expected $want"; cat "$log"; exit 1; fi
  if ! grep -Eq -- "$regex" "$log"; then echo "FAIL: $log does not match /$regex/"; cat "$log"; exit 1; fi
  echo "ok: $* -> exit $rc, /$regex/"
}
intact() {  # intact STORE SAVED_MANIFEST: the previous good state
  cmp "$1/manifest.json" "$2"
  python3 "$HERE/check_store_files.py" "$1" | tee files.txt
  grep -q " 0 temporary" files.txt || { echo "FAIL: temporary files left"; exit 1; }
}

# 1. The store's parent is a regular file.
gen --output blocker/store
echo "not a directory" > blocker
run_expect 1 "blocker/store/borders: cannot create the directory" blocked.txt run job.yaml
test ! -e blocker/store

# 2. A directory in the way of tile 1_1's file, after a good run, with a changed config
#    so that every tile is rebuilt.
gen
run_expect 0 "12 built" good.txt run job.yaml
cp out/job/manifest.json manifest.saved
gen --tolerances 0.25,1,5
rm out/job/tiles/1_1.tnt; mkdir out/job/tiles/1_1.tnt
run_expect 1 "1 of 12 tile\(s\) failed \(first: tile 1_1: .*tiles/1_1.tnt: cannot write \(rename .*Is a directory" \
  isdir.txt run job.yaml
grep -q "\[error\] \[tile 1_1\] failed" isdir.txt
intact out/job manifest.saved
rmdir out/job/tiles/1_1.tnt
run_expect 0 ", 0 failed" isdir_resume.txt run job.yaml --resume
# The first round reuses the 11 tiles the failed run built; the vetoed round then
# rebuilds the tiles of the borders whose keep-sets changed, as a fresh run does.
n=$(sed '/border vetoes:/q' isdir_resume.txt | grep -c "unchanged (input hash")
[ "$n" -eq 11 ] || { echo "FAIL: $n tiles reused in the first round, expected 11"; exit 1; }
grep -qE "^\[info\] \[tile 1_1\] [0-9]+ samples" isdir_resume.txt
mv out/job out/resumed
run_expect 0 "12 built" isdir_fresh.txt run job.yaml
diff -r out/resumed out/job
rm -rf out/resumed

# 3. Disk full while the tiles are written.
cp out/job/manifest.json manifest.saved
gen --tolerances 0.25,1,4
mkdir -p mnt
if [ -z "${NO_MOUNT:-}" ] && mount -t tmpfs -o size=3M tmpfs mnt 2>/dev/null; then
  trap 'umount "$WORK/mnt" 2>/dev/null || true' EXIT
  echo "disk full: a 3 MiB tmpfs"
  cp -r out/job mnt/job
  sed -i "s#output: out/job#output: mnt/job#" job.yaml
  # Leave about 40 KiB: enough for the border files (about 1 KiB each), not for a tile
  # (about 100 KiB).
  free=$(df --output=avail -B1 mnt | tail -1)
  dd if=/dev/zero of=mnt/filler bs=4096 count=$(( (free - 40960) / 4096 )) status=none
  run_expect 1 "tile\(s\) failed \(first: tile [0-9]+_[0-9]+: .*No space left on device" full.txt run job.yaml
  intact mnt/job manifest.saved
  rm mnt/filler
  run_expect 0 ", 0 failed" full_resume.txt run job.yaml --resume
  STORE=mnt/job
else
  echo "disk full: mount not permitted here; TNM_TEST_FAIL_WRITE=.tnt injection"
  rc=0; TNM_TEST_FAIL_WRITE=.tnt "$TNM" run job.yaml > full.txt 2>&1 || rc=$?
  [ "$rc" -eq 1 ] && grep -Eq "12 of 12 tile\(s\) failed .*No space left on device" full.txt || { cat full.txt; exit 1; }
  echo "ok: injected disk full -> exit 1"
  intact out/job manifest.saved
  run_expect 0 "12 built, 0 unchanged \(skipped\), 0 failed" full_resume.txt run job.yaml --resume
  STORE=out/job
fi
cp -r "$STORE" resumed
rm -rf "$STORE"
run_expect 0 "12 built" full_fresh.txt run job.yaml
diff -r resumed "$STORE"
echo "write fault checks passed"
