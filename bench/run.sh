#!/usr/bin/env bash
# bench/run.sh [--quick] [extra tnm_bench args]: builds tnm_bench (build-bench), times
# the tiled `tnm run` at 1 and 2 threads when the tiled pipeline works, runs the bench
# (one Markdown table + a one-line summary on stdout) and appends the run to
# bench/RESULTS.md with the machine, date and git commit.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${TNM_BENCH_BUILD:-$root/build-bench}"
work="${TNM_BENCH_WORK:-${TMPDIR:-/tmp}/tnm_bench.$$}"
quick=0
for a in "$@"; do [[ "$a" == "--quick" ]] && quick=1; done

if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
fi
cmake --build "$build" --target tnm_bench -j"$(nproc)" >&2
bench="$build/bench/tnm_bench"
mkdir -p "$work"
trap 'rm -rf "$work"' EXIT

# Tiled pipeline, 9 tiles: `tnm run --threads 1` vs `--threads 2` (never a made-up number).
tiled="n/a (tiled pipeline not available)"
tnm="${TNM_BIN:-}"
if [[ -z "$tnm" ]]; then
  if cmake --build "$build" --target tnm -j"$(nproc)" >&2 2>/dev/null; then tnm="$build/src/app/tnm"; fi
fi
if [[ -n "$tnm" && -x "$tnm" ]]; then
  cells=$([[ $quick == 1 ]] && echo 250000 || echo 1000000)
  cfg="$("$bench" --gen-tiled "$work/tiled" "$cells")"
  t() { local s e; s=$(date +%s.%N); "$tnm" run "$cfg" --threads "$1" >"$work/tiled/run$1.log" 2>&1 || return 1
        e=$(date +%s.%N); echo "$e - $s" | bc; }
  if t1=$(t 1) && rm -rf "$work/tiled/out" && t2=$(t 2); then
    tiles=$(ls "$work/tiled/out/tiles" 2>/dev/null | grep -c '\.tnt$' || true)
    pre=""; [[ "$tiles" -lt 8 ]] && pre="n/a (tiled pipeline not available: only $tiles tile(s) written; single-job times) "
    tiled=$(printf '%s%s cells, %s tiles: 1 thread %.2f s, 2 threads %.2f s, speed-up %.2fx' \
      "$pre" "$cells" "$tiles" "$t1" "$t2" "$(echo "$t1 / $t2" | bc -l)")
  else
    tiled="n/a (tiled pipeline not available: tnm run failed, see log)"
    tail -5 "$work"/tiled/run*.log >&2 || true
  fi
fi

start=$(date +%s)
table="$("$bench" --work "$work/bench" --tiled "$tiled" "$@")"
elapsed=$(( $(date +%s) - start ))
echo "$table"

{
  echo
  echo "## $(date -u +%Y-%m-%dT%H:%MZ) $([[ $quick == 1 ]] && echo quick || echo full) run"
  echo
  echo "- machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/{print $2}') GiB RAM"
  echo "- commit: $(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- src || echo ' (src/ has uncommitted changes)')"
  echo "- args: ${*:-(none)}; bench wall time ${elapsed} s"
  echo
  echo "$table"
} >> "$root/bench/RESULTS.md"
