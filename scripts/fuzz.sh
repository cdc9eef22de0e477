#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for a bounded time each (default 60 s; not part of CI).
#   scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 300 ply safetensors
# Builds with clang (ASan + UBSan + libFuzzer) into build-fuzz/ (RAG6D_FUZZ_BUILD_DIR to change).
# Each target starts from its seed corpus tests/fuzz/corpus/<target>/ and grows a working corpus in
# build-fuzz/fuzz/<target>/corpus (kept between runs); a crash, sanitizer report, leak or hang
# (> 10 s per input) is saved as build-fuzz/fuzz/<target>/crash-* etc. and the script exits non-zero.
# Reproduce one with: build-fuzz/tests/fuzz/fuzz_<target> <that file>
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="${RAG6D_FUZZ_BUILD_DIR:-$root/build-fuzz}"
cxx="${CXX_FUZZ:-clang++-14}"

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for source in "$root"/tests/fuzz/fuzz_*.cpp; do
    name="$(basename "$source" .cpp)"
    targets+=("${name#fuzz_}")
  done
fi

if [ -z "${RAG6D_FUZZ_SKIP_BUILD:-}" ]; then  # set it to run programs built earlier, e.g. while others build
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" -DRAG6D_FUZZ=ON >/dev/null
  cmake --build "$build" -j2 --target $(printf 'fuzz_%s ' "${targets[@]}")
fi

# Abort on the first UBSan report, with a stack; leaks count as failures too.
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1"
export OMP_NUM_THREADS=1 RAG6D_QUIET=1
failed=()
for target in "${targets[@]}"; do
  out="$build/fuzz/$target"
  mkdir -p "$out/corpus" "$out/tmp"
  echo "== fuzz_$target: ${seconds} s"
  if TMPDIR="$out/tmp" "$build/tests/fuzz/fuzz_$target" "$out/corpus" "$root/tests/fuzz/corpus/$target" \
      -dict="$root/tests/fuzz/bop.dict" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -artifact_prefix="$out/" -print_final_stats=1 >"$out/log.txt" 2>&1; then
    grep -E '^stat::number_of_executed_units|^#[0-9]+.*DONE' "$out/log.txt" | tail -2 || true
  else
    failed+=("$target")
    grep -E 'ERROR|runtime error|SUMMARY|Test unit written' "$out/log.txt" | head -5 || true
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failures in: ${failed[*]} (logs in $build/fuzz/<target>/log.txt)"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets ran ${seconds} s each without a finding"
