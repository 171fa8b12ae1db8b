#!/usr/bin/env bash
# Bounded fuzz run of every untrusted input format, without cargo-fuzz: builds the fuzz
# targets once with the coverage instrumentation cargo-fuzz gives them (libFuzzer's
# SanitizerCoverage: 8-bit edge counters, the PC table, compare tracing, stack depth) and runs
# each for a while from its committed seeds. New inputs go to a temporary folder, so the
# committed corpus stays as it is.
#
#   scripts/fuzz.sh                 (each target for its default time, below)
#   FUZZ_SECONDS=60 scripts/fuzz.sh assemble snapshot
#
# Why not `cargo fuzz run` here: installing cargo-fuzz compiles it from source (minutes of
# CI's 2 cores on every fresh machine), and it builds the same binaries this does. No
# AddressSanitizer: the workspace forbids unsafe code and the fuzzed crates link no C, so ASan
# would watch only libFuzzer itself, at half the speed; what the fuzzers look for is a panic (a slice out of
# range, an unwrap, an overflow: debug assertions and overflow checks are on, as cargo-fuzz
# has them without -O). A hang shows as a run that does not end.
# `cargo fuzz run <target>` (RUSTC_BOOTSTRAP=1 on stable) still works on the same fuzz/ crate.
#
# Exit 0: no target crashed. Otherwise the failing target's output (and its crash input
# under fuzz/artifacts/) says what.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

all=(assemble disasm_roundtrip scenario snapshot rom_image symbols cpm dwarf_table core)
targets=("${@:-${all[@]}}")
host="$(rustc -vV | sed -n 's/^host: //p')"

# Per-target seeds: the assembler also starts from the compatibility corpus and the firmware.
seeds() {
  case "$1" in
    assemble) echo "corpus/assemble ../tests/asm-corpus ../asm-learner" ;;
    dwarf_table) echo "corpus/dwarf_table ../asm-learner/dwarfs" ;;
    *) echo "corpus/$1" ;;
  esac
}
# Seconds per target (FUZZ_SECONDS overrides): the two assembler targets have the largest
# input space.
budget() {
  if [ -n "${FUZZ_SECONDS:-}" ]; then echo "$FUZZ_SECONDS"; return; fi
  case "$1" in
    assemble | disasm_roundtrip) echo 20 ;;
    *) echo 10 ;;
  esac
}

# --target keeps the instrumentation off build scripts and proc macros (as cargo-fuzz does).
export RUSTFLAGS="${RUSTFLAGS:-} --cfg fuzzing -Cpasses=sancov-module \
 -Cllvm-args=-sanitizer-coverage-level=4 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters \
 -Cllvm-args=-sanitizer-coverage-pc-table -Cllvm-args=-sanitizer-coverage-trace-compares \
 -Cllvm-args=-sanitizer-coverage-stack-depth -Cdebug-assertions -Coverflow-checks"
bins=()
for t in "${targets[@]}"; do bins+=(--bin "$t"); done
cargo build --release --target "$host" "${bins[@]}"

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
mkdir -p artifacts
# One target for its budget; a crash prints the end of its log and fails.
fuzz_one() {
  local t="$1" s runs
  mkdir -p "$out/$t" "artifacts/$t"
  s="$(budget "$t")"
  # shellcheck disable=SC2046 # the seed folders are words
  "target/$host/release/$t" -artifact_prefix="artifacts/$t/" -max_total_time="$s" \
    -max_len=4096 -print_final_stats=1 "$out/$t" $(seeds "$t") 2>"$out/$t.log" || {
    tail -n 40 "$out/$t.log"
    echo "fuzz: $t crashed (input in fuzz/artifacts/$t/)"
    return 1
  }
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$t.log")"
  echo "fuzz: $t ran ${s} s, ${runs:-?} inputs, no crash"
}

# The targets side by side, one per core (each is a single-threaded libFuzzer process with
# its own output folder): the same fuzzing in half the time on CI's two cores.
jobs="${FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}"
failed=0
running=()
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  running+=("$!")
  if [ "${#running[@]}" -ge "$jobs" ]; then
    wait "${running[0]}" || failed=1
    running=("${running[@]:1}")
  fi
done
for p in "${running[@]}"; do
  wait "$p" || failed=1
done
exit "$failed"
