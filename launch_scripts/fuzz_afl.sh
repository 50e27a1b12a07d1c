#!/usr/bin/env bash
# Coverage-guided fuzzing (#13 item 1) with AFL++ through afl.rs, on the stable toolchain: each
# target of tests/fuzz_targets (or those in TARGETS) for EXECUTIONS executions (AFL's -E), or
# else for SECONDS_PER_TARGET (default 300), starting from its seeds. Prints each target's executions, corpus (inputs reaching new code),
# edge coverage and crashes; a crash's input is in runs/afl/<target>/default/crashes/ (make it
# a regression test named after what it found). Installs cargo-afl and builds AFL++ the first
# time (a few minutes). Builds in target/afl: AFL's instrumentation must not touch target/release.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${EXECUTIONS:-}" ]; then budget=(-E "$EXECUTIONS"); else budget=(-V "${SECONDS_PER_TARGET:-300}"); fi
work=${WORK:-runs/afl}
command -v cargo-afl > /dev/null || cargo install cargo-afl --locked --version 0.18.2
cargo afl config --build > /dev/null 2>&1 || true  # already built is fine; a real failure shows below
export CARGO_TARGET_DIR=target/afl
cargo afl build --release --quiet --features afl --example afl_fuzz
harness=target/afl/release/examples/afl_fuzz
targets=${TARGETS:-$($harness --list)}
status=0
printf '%-14s %12s %8s %8s %9s %8s\n' target executions seconds corpus coverage crashes
for target in $targets; do
  rm -rf "$work/$target"
  $harness --seeds "$target" "$work/$target/in"
  AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_AFFINITY=1 \
    cargo afl fuzz -i "$work/$target/in" -o "$work/$target" "${budget[@]}" "$harness" "$target" > "$work/$target.log" 2>&1 \
    || { echo "$target: afl-fuzz failed, see $work/$target.log"; tail -5 "$work/$target.log"; status=1; continue; }
  stats=$work/$target/default/fuzzer_stats
  field() { awk -F' *: *' -v k="$1" '$1 == k { v = $2 } END { print (v == "" ? 0 : v) }' "$stats"; }
  crashes=$(field saved_crashes)
  elapsed=$(( $(field last_update) - $(field start_time) ))
  printf '%-14s %12s %8s %8s %9s %8s\n' "$target" "$(field execs_done)" "$elapsed" "$(field corpus_count)" "$(field bitmap_cvg)" "$crashes"
  [ "$crashes" = 0 ] || status=1
done
exit $status
