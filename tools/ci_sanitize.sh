#!/usr/bin/env bash
# The sanitizer and fuzz stages: the whole suite again under AddressSanitizer +
# UndefinedBehaviorSanitizer (RelWithDebInfo, any report fails the test), then a short run of
# every fuzz target. Run after the README's two set-up commands (it needs the packages).
# Not part of .ci/run for now: on 2 cores a cold sanitizer build plus suite takes 40-60 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
# After the README's two lines: the whole suite again under AddressSanitizer + UndefinedBehavior-
# Sanitizer (RelWithDebInfo, any report fails the test), then a short run of every fuzz target.
echo "ci: sanitizer build and suite (ASan + UBSan, halt_on_error=1)"
start=$(date +%s)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHULK_SANITIZE=ON -DHULK_BUILD_FAST=OFF >/dev/null
cmake --build build-asan -j2
ASAN_OPTIONS=halt_on_error=1:detect_leaks=0:abort_on_error=1 \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2
echo "ci: sanitizer stage took $(( $(date +%s) - start )) s"
echo "ci: fuzz targets, 30 s each"
/usr/bin/python3 tests/fuzz/run_fuzz.py --seconds "$seconds"
