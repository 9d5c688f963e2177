#!/usr/bin/env bash
# bench/run.sh [--quick] [extra tnm_bench args]: builds tnm_bench (build-bench), times
# the tiled `tnm run` at 1 and 2 threads when the tiled pipeline works, runs the bench
# (one Markdown table + a one-line summary on stdout) and appends the run to
# bench/RESULTS.md with the machine, date and git commit. ctest runs it with --quick as
# a smoke test (bench.quick): TNM_BENCH_NO_BUILD=1 uses the targets as built,
# TNM_BENCH_RESULTS names the file the run is appended to.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${TNM_BENCH_BUILD:-$root/build-bench}"
work="${TNM_BENCH_WORK:-${TMPDIR:-/tmp}/tnm_bench.$$}"
quick=0
for a in "$@"; do [[ "$a" == "--quick" ]] && quick=1; done

if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
fi
no_build="${TNM_BENCH_NO_BUILD:-0}"
results="${TNM_BENCH_RESULTS:-$root/bench/RESULTS.md}"
[[ $no_build == 1 ]] || cmake --build "$build" --target tnm_bench -j"$(nproc)" >&2
bench="$build/bench/tnm_bench"
mkdir -p "$work"
trap 'rm -rf "$work"' EXIT

verdict() { [[ $(echo "$1" | bc -l) == 1 ]] && echo met || echo MISSED; }

# Tiled pipeline, 4 x 4 tiles: `tnm run --threads 1` vs `--threads 2` (never a made-up
# number), and peak memory of a 1-tile vs the 16-tile domain of the same tile size.
tiled="n/a (tiled pipeline not available)"
ok=0
tnm="${TNM_BIN:-}"
if [[ -z "$tnm" ]]; then
  if [[ $no_build == 1 ]] || cmake --build "$build" --target tnm -j"$(nproc)" >&2 2>/dev/null; then tnm="$build/src/app/tnm"; fi
fi
if [[ -n "$tnm" && -x "$tnm" ]]; then
  per_tile=$([[ $quick == 1 ]] && echo 16384 || echo 262144)
  cells=$((16 * per_tile))
  cfg="$("$bench" --gen-tiled "$work/tiled" "$cells" 4)"
  cfg1="$("$bench" --gen-tiled "$work/tile1" "$per_tile" 1)"
  # t CONFIG THREADS: wall seconds of one run (its log beside the config).
  t() { local s e d; d=$(dirname "$1"); rm -rf "$d/out"; s=$(date +%s.%N)
        "$tnm" run "$1" --threads "$2" --progress none >"$d/run$2.log" 2>&1 || return 1
        e=$(date +%s.%N); echo "$e - $s" | bc; }
  peak() { sed -n 's/.*peak memory \([0-9.]*\) MiB.*/\1/p' "$1" | tail -1; }
  # Each thread count's time is the minimum of `reps` runs, 1 and 2 threads alternating:
  # a VM's timings drift by 20-35 % between minutes, and the minimum is the run least
  # disturbed by its neighbours (the quick run does one of each). Five, not three: the
  # 2-thread runs, which need both vCPUs undisturbed at once, spread the most (2.68 to
  # 2.99 s within one minute, session 13), and every run is printed. Seven since
  # session 15: noise only adds time, and more to a 2-thread run than to a 1-thread one,
  # so with few runs the ratio of minimums is biased low (the same code gave 2-thread
  # minimums of 2.66 to 2.85 s in one day; two independent 1-thread runs side by side
  # each took 8-10 % longer than one alone).
  reps=$([[ $quick == 1 ]] && echo 1 || echo 7)
  min() { echo "if ($1 < $2) $1 else $2" | bc -l; }
  ok=1; t1=1000000; t2=1000000; all1=""; all2=""; pairs=""
  for ((i = 0; i < reps && ok; ++i)); do
    if a=$(t "$cfg" 1) && m16=$(peak "$work/tiled/run1.log") && b=$(t "$cfg" 2); then
      t1=$(min "$a" "$t1"); t2=$(min "$b" "$t2")
      all1+=$(printf ' %.2f' "$a"); all2+=$(printf ' %.2f' "$b")
      pairs+=$(printf ' %.2f' "$(echo "$a / $b" | bc -l)")
    else
      ok=0
    fi
  done
  if [[ $ok == 1 ]] && t "$cfg1" 1 >/dev/null; then
    m1=$(peak "$work/tile1/run1.log")
    tiles=$(ls "$work/tiled/out/tiles" 2>/dev/null | grep -c '\.tnt$' || true)
    speedup=$(echo "$t1 / $t2" | bc -l); ratio=$(echo "$m16 / $m1" | bc -l)
    # Also each 1-thread run over the 2-thread run after it, and their median: a pair
    # shares its minute, so a drift through the run cancels (the verdict stays on the
    # minimums).
    median=$(tr ' ' '\n' <<<"${pairs# }" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}')
    tiled=$(printf '%s cells, %s tiles, min of %s runs: 1 thread %.2f s (%s), 2 threads %.2f s (%s), speed-up %.2fx (%s >= 1.9; paired runs %s, median %.2fx); peak memory 1 thread: 16 tiles %s MiB, 1 tile %s MiB (ratio %.2f, %s <= 1.15)' \
      "$cells" "$tiles" "$reps" "$t1" "${all1# }" "$t2" "${all2# }" "$speedup" "$(verdict "$speedup >= 1.9")" "${pairs# }" "$median" \
      "$m16" "$m1" "$ratio" "$(verdict "$ratio <= 1.15")")
  else
    tiled="n/a (tiled pipeline not available: tnm run failed, see log)"
    tail -5 "$work"/tiled/run*.log "$work"/tile1/run*.log >&2 || true
  fi
fi

# Memory through the CLI: one large tile (4.2M cells; 262k in the quick run), one
# thread, the process's whole peak RSS (code, GDAL, PROJ and the pre-pass included) over
# the tile's cells, against the 150 B/cell bar. The table's in-process cases report the
# same bar above the RSS before each case; this is what a user of `tnm run` sees. The
# median of 3 runs, every run printed. The peak also depends on where the job lies: the
# path's strings shift the heap's layout (session 14: at glibc's 32 MiB mmap threshold
# this job peaked at 567 or 664 MiB by directory; at 1 MiB, 555 MiB for 10 of 11
# directories and 602 for one).
if [[ -n "$tnm" && -x "$tnm" && $ok == 1 ]]; then
  big=$([[ $quick == 1 ]] && echo 262144 || echo 4194304)
  bcfg="$("$bench" --gen-tiled "$work/big" "$big" 1)"
  peaks=""; btimes=""; bok=1
  for ((i = 0; i < 3 && bok; ++i)); do
    if bt=$(t "$bcfg" 1) && bpeak=$(peak "$work/big/run1.log") && [[ -n "$bpeak" ]]; then
      peaks+=" $bpeak"; btimes+=$(printf ' %.2f' "$bt")
    else
      bok=0
    fi
  done
  if [[ $bok == 1 ]]; then
    bmed=$(tr ' ' '\n' <<<"${peaks# }" | sort -g | sed -n 2p)
    per=$(echo "$bmed * 1048576 / $big" | bc -l)
    tiled+=$(printf '; one %s-cell tile through tnm run, 1 thread, 3 runs: %s s, peak%s MiB, median %.0f B/cell of the whole process (%s <= 150)' \
      "$big" "${btimes# }" "$peaks" "$per" "$(verdict "$per <= 150")")
  else
    tiled+="; one-tile memory run: n/a (tnm run failed, see log)"
    tail -5 "$work"/big/run*.log >&2 || true
  fi
fi

# A 4x larger domain (16.8M cells, 8 x 8 tiles of the same size), full run only: the
# 2-thread speed-up where the process's fixed serial part (about 0.07 s to load GDAL's
# libraries, the plan, the finalize) weighs a quarter as much. Information, not a
# second verdict: the bar above is judged on the 4.2M-cell job.
if [[ -n "$tnm" && -x "$tnm" && $ok == 1 && $quick == 0 ]]; then
  lcfg="$("$bench" --gen-tiled "$work/large" 16777216 8)"
  l1=1000000; l2=1000000; lok=1
  for ((i = 0; i < 3 && lok; ++i)); do
    if x=$(t "$lcfg" 1) && y=$(t "$lcfg" 2); then l1=$(min "$x" "$l1"); l2=$(min "$y" "$l2"); else lok=0; fi
  done
  if [[ $lok == 1 ]]; then
    tiled+=$(printf '; 16777216 cells in 64 tiles, min of 3 runs: 1 thread %.2f s, 2 threads %.2f s, speed-up %.2fx' \
      "$l1" "$l2" "$(echo "$l1 / $l2" | bc -l)")
  else
    tiled+="; 64-tile run: n/a (tnm run failed, see log)"
  fi
  rm -rf "$work/large"
fi

# Scattered points: the same kind of job with its terrain as a CSV of the posts, each
# moved up to 3 m (the reader's index and the CDT of scattered samples), 16 tiles, the
# minimum of 3 runs at each thread count (1 in the quick run).
points="n/a (tiled pipeline not available)"
if [[ -n "$tnm" && -x "$tnm" && $ok == 1 ]]; then
  np=$([[ $quick == 1 ]] && echo 65536 || echo 1048576)
  pcfg="$("$bench" --gen-tiled "$work/points" "$np" 4 --points)"
  preps=$([[ $quick == 1 ]] && echo 1 || echo 3)
  a=1000000; b=1000000; pok=1
  for ((i = 0; i < preps && pok; ++i)); do
    if x=$(t "$pcfg" 1) && y=$(t "$pcfg" 2); then a=$(min "$x" "$a"); b=$(min "$y" "$b"); else pok=0; fi
  done
  if [[ $pok == 1 ]]; then
    points=$(printf '%s points (CSV), 4 x 4 tiles, min of %s runs: 1 thread %.2f s (%.0f points/s), 2 threads %.2f s, speed-up %.2fx' \
      "$np" "$preps" "$a" "$(echo "$np / $a" | bc -l)" "$b" "$(echo "$a / $b" | bc -l)")
  else
    points="n/a (tnm run failed on the points job, see log)"
    tail -5 "$work"/points/run*.log >&2 || true
  fi
fi

start=$(date +%s)
table="$("$bench" --work "$work/bench" --tiled "$tiled" --tiled-points "$points" "$@")"
elapsed=$(( $(date +%s) - start ))
echo "$table"
# Every case has its level rows (they carry the CGAL ratios): a table without them is a
# bench failure, not a result.
if ! grep -q '| level eps ' <<<"$table" || ! grep -q '| decimate (all levels) |' <<<"$table"; then
  echo "bench/run.sh: the table has no level rows" >&2
  exit 1
fi

{
  echo
  echo "## $(date -u +%Y-%m-%dT%H:%MZ) $([[ $quick == 1 ]] && echo quick || echo full) run"
  echo
  echo "- machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/{print $2}') GiB RAM"
  echo "- commit: $(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- src || echo ' (src/ has uncommitted changes)')"
  echo "- args: ${*:-(none)}; bench wall time ${elapsed} s"
  echo
  echo "$table"
} >> "$results"
