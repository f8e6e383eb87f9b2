#!/usr/bin/env bash
# Every test: the GoogleTest suite with warnings as errors, the same suite
# under AddressSanitizer + UndefinedBehaviorSanitizer, and the pytest suite of
# analysis/.  Installs what is missing first (Chromium too, for duet view's page).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh --browser  # Chromium: the browser test of duet view's page
jobs=${DUET_JOBS:-2}

echo "== build (Release, -Werror) and test"
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DDUET_WERROR=ON >/dev/null
cmake --build build-test -j"$jobs"
ctest --test-dir build-test -j"$jobs" --output-on-failure

echo "== build (ASan + UBSan, -Werror) and test"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDUET_SANITIZE=ON -DDUET_WERROR=ON \
      -DDUET_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j"$jobs" --output-on-failure

if compgen -G "analysis/tests/test_*.py" >/dev/null; then
  echo "== analysis (pytest)"
  # The tests that make real files with the tool use the Release build above (analysis/tests/conftest.py).
  DUET_BINARY="$PWD/build-test/experiments/duet" /usr/bin/python3 -m pytest -q -rs analysis/tests
fi
