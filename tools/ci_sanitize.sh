#!/usr/bin/env bash
# The sanitizer stage of CI (.ci/run runs it after the README's two set-up commands, which install
# the packages): the test suite again on an AddressSanitizer + UndefinedBehaviorSanitizer build
# (gcc, -O1 -g1 with assertions, any report aborts the test), then every fuzz target (clang
# libFuzzer, ASan + UBSan) over its seeds and regression inputs and for SECONDS of fuzzing each.
#   tools/ci_sanitize.sh [SECONDS]      (default 20)
# Leak checking is the fuzzers' (over the readers): in the suite, OpenMPI and the other libraries
# keep memory until exit. Tests left out under the sanitizers are labelled `no_sanitizer` (tests/CMakeLists.txt says
# why); everything else runs.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
start=$(date +%s)
echo "ci: sanitizer build (ASan + UBSan, build-asan)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DHULK_SANITIZE=ON \
  -DHULK_BUILD_FAST=OFF -DHULK_EXAMPLES=OFF >/dev/null
cmake --build build-asan -j2
echo "ci: sanitizer build took $(( $(date +%s) - start )) s; the suite under ASan + UBSan (halt_on_error=1)"
ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=0 \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -LE no_sanitizer
echo "ci: sanitizer build and suite took $(( $(date +%s) - start )) s; fuzz targets, ${seconds} s each"
/usr/bin/python3 tests/fuzz/run_fuzz.py --seconds "$seconds"
echo "ci: sanitizer stage took $(( $(date +%s) - start )) s"
