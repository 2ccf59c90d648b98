#!/usr/bin/env bash
# The test command: bootstraps .venv with test dependencies, then runs the suite on all cores.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/bootstrap.sh" --test
cd "$ROOT"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export MPLBACKEND=Agg
exec "$ROOT/.venv/bin/python" -m pytest -n "${STANCE_TEST_WORKERS:-2}" "$@"
