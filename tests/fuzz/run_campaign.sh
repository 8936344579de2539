#!/usr/bin/env bash
# A time-boxed fuzz campaign over every harness (or those named): builds the `fuzz` preset
# (clang, libFuzzer, ASan/UBSan) into build-fuzz/, then runs each harness for SECONDS on its
# growing corpus (build-fuzz/campaign/corpus/<harness>, seeded from tests/fuzz/corpus/<harness>).
#   bash tests/fuzz/run_campaign.sh [--seconds S] [--jobs J] [HARNESS...]
# HOCAP_FUZZ_BUILD=DIR uses another build folder (a second campaign beside a running one).
# Findings: a crash, an uncaught exception or a sanitizer report fails the run (exit 1), its
# input kept in build-fuzz/campaign/findings/<harness>/ (add it to tests/fuzz/corpus/<harness>/
# once fixed). A slow input (over 5 s) or one using over 2 GiB is printed and kept, not failed:
# on a busy machine those are noise until reproduced. Every run adds a line per harness to
# build-fuzz/campaign/ledger.tsv (date, harness, seconds, executions, corpus size, findings),
# so the time each harness has had adds up over runs.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$repo"
seconds=20
jobs=1
only=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    -*) echo "run_campaign.sh: unknown option $1" >&2; exit 2 ;;
    *) only+=("$1"); shift ;;
  esac
done

export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$repo} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
build=${HOCAP_FUZZ_BUILD:-build-fuzz}
if [ ! -f "$build/CMakeCache.txt" ]; then
  if [ "$build" = build-fuzz ]; then cmake --preset fuzz >/dev/null
  else cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
         -DCMAKE_CXX_COMPILER=clang++ -DHOCAP_FUZZ=ON >/dev/null
  fi
fi
cmake --build "$build" -j"$(nproc)"

harnesses=("${only[@]}")
if [ ${#harnesses[@]} -eq 0 ]; then
  mapfile -t harnesses < <(sed -n '/^set(HOCAP_FUZZ_HARNESSES/,/)/p' tests/fuzz/CMakeLists.txt |
                           tr ' ()' '\n\n\n' | grep -E '^[a-z0-9_]+$' | grep -v '^set$')
fi

dictionary_of() {
  case "$1" in
    npy|npz|label_npz) echo tests/fuzz/dict/npy.dict ;;
    pickle|mano) echo tests/fuzz/dict/pickle.dict ;;
    json_*) echo tests/fuzz/dict/json.dict ;;
    yaml_*) echo tests/fuzz/dict/yaml.dict ;;
  esac
}

camp=$build/campaign
mkdir -p "$camp"
ledger=$camp/ledger.tsv
[ -f "$ledger" ] || printf 'date\tharness\tseconds\texecutions\tcorpus\tcrashes\ttimeouts\tooms\n' > "$ledger"
# ASan's own limits match the oracle: more than 2 GiB is a finding, not a machine brought down.
export ASAN_OPTIONS=${ASAN_OPTIONS:-allocator_may_return_null=1:detect_leaks=1:malloc_limit_mb=2048}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Leaks inside third-party libraries that we cannot fix, each named with its input.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$repo/tests/fuzz/lsan.supp}
failed=()
printf '%-18s %8s %12s %8s %s\n' harness seconds executions corpus findings
for h in "${harnesses[@]}"; do
  bin=$build/tests/fuzz/fuzz_$h
  [ -x "$bin" ] || { echo "no harness $h (known: see tests/fuzz/CMakeLists.txt)" >&2; exit 2; }
  corpus=$camp/corpus/$h findings=$camp/findings/$h
  mkdir -p "$corpus" "$findings"
  dict=$(dictionary_of "$h")
  log=$camp/$h.log
  # Findings of this run only: files an earlier campaign left there (fixed since, and in the
  # corpus) do not fail this one.
  started=$camp/.started-$h
  : > "$started"
  set +e
  TMPDIR=$(mktemp -d) "$bin" -fork="$jobs" -ignore_timeouts=1 -ignore_ooms=1 -max_total_time="$seconds" \
    -timeout=5 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$findings/" ${dict:+-dict=$dict} "$corpus" "tests/fuzz/corpus/$h" > "$log" 2>&1
  rc=$?
  set -e
  last=$(grep -E '^#[0-9]+:' "$log" | tail -n 1 || true)
  execs=$(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last")
  counts=$(sed -nE 's/.*oom\/timeout\/crash: ([0-9]+)\/([0-9]+)\/([0-9]+).*/\1 \2 \3/p' <<<"$last")
  read -r ooms timeouts crashes <<<"${counts:-0 0 0}"
  crash_files=$(find "$findings" -maxdepth 1 -type f -newer "$started" \( -name 'crash-*' -o -name 'leak-*' -o -name 'fuzz-*' \) | wc -l)
  size=$(find "$corpus" -type f | wc -l)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$h" "$seconds" "${execs:-0}" "$size" \
    "$crash_files" "$timeouts" "$ooms" >> "$ledger"
  note=none
  if [ "$crash_files" -gt 0 ] || { [ "$rc" -ne 0 ] && [ "${crashes:-0}" -gt 0 ]; }; then
    note="CRASH: see $log and $findings"
    failed+=("$h")
  elif [ "$rc" -ne 0 ] && [ -z "$last" ]; then
    note="harness did not run (exit $rc): see $log"
    failed+=("$h")
  elif [ "${timeouts:-0}" -gt 0 ] || [ "${ooms:-0}" -gt 0 ]; then
    note="slow or large inputs kept in $findings (timeouts $timeouts, over 2 GiB $ooms)"
  fi
  printf '%-18s %8s %12s %8s %s\n' "$h" "$seconds" "${execs:-0}" "$size" "$note"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz campaign: findings in ${failed[*]}" >&2
  exit 1
fi
echo "fuzz campaign: ${#harnesses[@]} harnesses, no crash"
