#!/usr/bin/env bash
# Set-up (scripts/setup.sh) and then every test: the C++ kernel tests run
# inside pytest (tests/test_kernels_cpp.py), so one pytest run reports all.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PY=/usr/bin/python3
[ -x .venv/bin/python ] && PY=.venv/bin/python
export PYTHONPATH="$PWD/postprocess${PYTHONPATH:+:$PYTHONPATH}"
exec "$PY" -m pytest -q tests "$@"
