#!/usr/bin/env bash
# The main job: set-up, then chains form in a field and a small suspension is
# sheared with the field on and off; prints the wall stress of each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python examples/demo.py "$@"
