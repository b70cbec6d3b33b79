#!/usr/bin/env bash
# Fuzzes the readers: builds the libFuzzer targets of fuzz/ with clang (address and
# undefined-behaviour sanitizers, LEGSYNC_BUILD_FUZZERS) in build-fuzz/, runs toml_guard_sweep
# (toml++'s whitespace test on every code point, and every troublesome character at every
# position of four scenario seeds; see fuzz/toml_guard_sweep.cpp), then runs each fuzzer for SECONDS (default 60) from its
# checked-in corpus (fuzz/corpus/<reader>/). Fails on any
# finding: a crash, an exception other than the reader's own error, a sanitizer report, a
# hang (one input for longer than LEGSYNC_FUZZ_TIMEOUT seconds, default 30) or running out
# of memory. A finding's input is left in build-fuzz/findings/; replay it with
#   build-fuzz/fuzz/<reader>_fuzzer build-fuzz/findings/<file>
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: scripts/fuzz.sh [SECONDS]   (SECONDS per fuzzer, a whole number >= 1)" >&2
  exit 2
fi
build="${LEGSYNC_FUZZ_BUILD:-build-fuzz}"
timeout="${LEGSYNC_FUZZ_TIMEOUT:-30}"
for tool in clang clang++; do
  command -v "$tool" > /dev/null || { echo "fuzz: $tool is needed (bash scripts/setup.sh)" >&2; exit 2; }
done

# The readers whose code is here; the recording reader once src/trajectory/recording.cpp is.
readers=(scenario_reader)
if [ -f src/trajectory/recording.cpp ]; then readers+=(recording_reader); fi
targets=()
for reader in "${readers[@]}"; do targets+=("${reader}_fuzzer"); done
targets+=(toml_guard_sweep)

echo "fuzz: building ${targets[*]} in $build"
start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLEGSYNC_BUILD_FUZZERS=ON -DLEGSYNC_BUILD_TESTS=OFF -DLEGSYNC_BUILD_APPS=OFF -DLEGSYNC_BUILD_BENCH=OFF \
  -DLEGSYNC_BUILD_PYTHON=OFF > "$build.configure.log" 2>&1 || { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j2 --target "${targets[@]}"
echo "fuzz: built in $(( $(date +%s) - start )) s"

mkdir -p "$build/findings"
failed=()
sweep_start=$(date +%s)
sweep_log="$build/findings/toml_guard_sweep.log"
# In findings/, where it leaves the input of a finding (toml_guard_sweep-finding.toml).
build_path=$(cd "$build" && pwd)
# First toml++'s whitespace test on every code point outside the stand-ins' ranges, then four
# seeds that hold every state of the guard (code, comments, all four kinds of string, line-
# ending backslashes, escapes, numbers): about 43000 inputs, 10-20 s. Every seed: minutes.
seeds=()
for seed in strings-every-kind paper reference-paper-antiphase broken-backslash-non-ascii; do
  seeds+=("$PWD/fuzz/corpus/scenario/$seed.toml")
done
if (cd "$build/findings" && "$build_path/fuzz/toml_guard_sweep" "${seeds[@]}") > "$sweep_log" 2>&1; then
  echo "fuzz: $(tail -n 1 "$sweep_log") in $(( $(date +%s) - sweep_start )) s"
else
  echo "fuzz: toml_guard_sweep FOUND A BUG (log $sweep_log):" >&2
  grep -E -A12 "runtime error|ERROR|==[0-9]+==|toml_guard_sweep:" "$sweep_log" | head -40 >&2
  failed+=(toml_guard_sweep)
fi
for reader in "${readers[@]}"; do
  name="${reader%_reader}"
  work="$build/corpus/$name"  # what this and earlier runs found; the checked-in seeds stay as they are
  mkdir -p "$work"
  log="$build/findings/${reader}_fuzzer.log"
  echo "fuzz: ${reader}_fuzzer for $seconds s (seeds fuzz/corpus/$name, log $log)"
  set +e
  "$build/fuzz/${reader}_fuzzer" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 \
    -artifact_prefix="$build/findings/${reader}-" -print_final_stats=1 "$work" "fuzz/corpus/$name" > "$log" 2>&1
  status=$?
  set -e
  grep -E "^(#[0-9]+[[:space:]]+DONE|stat::number_of_executed_units|stat::peak_rss_mb)" "$log" | sed 's/^/  /' || true
  if [ $status -ne 0 ]; then
    echo "fuzz: ${reader}_fuzzer FOUND A BUG (exit $status):" >&2
    grep -E -A12 "ERROR|runtime error|==[0-9]+==|Test unit written|not a .*Error|fuzzer \(" "$log" | head -60 >&2
    failed+=("${reader}_fuzzer")
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings in ${failed[*]}; inputs in $build/findings/" >&2
  exit 1
fi
echo "fuzz: no findings (${#readers[@]} fuzzer(s), $seconds s each)"
