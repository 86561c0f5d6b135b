#!/usr/bin/env bash
# Set-up (scripts/setup.sh) and then every test: the C++ kernel tests run
# inside pytest (tests/test_kernels_cpp.py), so one pytest run reports all.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PY=/usr/bin/python3
[ -x .venv/bin/python ] && PY=.venv/bin/python
export PYTHONPATH="$PWD/postprocess${PYTHONPATH:+:$PYTHONPATH}"
# the tests in MR_TEST_WORKERS processes (pytest-xdist; default 2, the 2 cores the suite is
# sized for), a file's tests in one (its module fixtures built once); 1: serial
W="${MR_TEST_WORKERS:-2}"
if [ "$W" -gt 1 ]; then
  exec "$PY" -m pytest -q -n "$W" --dist loadfile tests "$@"
fi
exec "$PY" -m pytest -q tests "$@"
