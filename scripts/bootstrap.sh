#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in .venv and install the four packages
# editable, with runtime (and, with --test, test) dependencies. Idempotent: a stamp file keyed on
# the requirement files skips pip when nothing changed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${STANCE_VENV:-$ROOT/.venv}"
WITH_TEST=0
[[ "${1:-}" == "--test" ]] && WITH_TEST=1

find_python312() {
  local c
  for c in "${STANCE_PYTHON:-}" python3.12 /usr/bin/python3.12 /usr/bin/python3 python3; do
    [[ -z "$c" ]] && continue
    if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys; sys.exit(0 if sys.version_info[:2]==(3,12) else 1)' 2>/dev/null; then
      command -v "$c"; return 0
    fi
  done
  if command -v pyenv >/dev/null 2>&1 || [[ -d "${PYENV_ROOT:-$HOME/.pyenv}/versions" ]]; then
    for c in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.12*/bin/python3.12; do
      [[ -x "$c" ]] && { echo "$c"; return 0; }
    done
  fi
  return 1
}

if [[ ! -x "$VENV/bin/python" ]]; then
  PY="$(find_python312)" || { echo "stance: CPython 3.12 is required (the ROS 2 Jazzy wheels are built for it only); set STANCE_PYTHON=/path/to/python3.12" >&2; exit 1; }
  echo "stance: creating $VENV with $PY" >&2
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2
fi

REQS=("$ROOT/requirements.txt")
[[ $WITH_TEST == 1 ]] && REQS+=("$ROOT/requirements-test.txt")
STAMP="$VENV/.stance-$( cat "${REQS[@]}" "$ROOT"/src/*/setup.py | sha1sum | cut -c1-12 )-$WITH_TEST"
if [[ ! -f "$STAMP" ]]; then
  echo "stance: installing dependencies into $VENV" >&2
  ARGS=()
  for r in "${REQS[@]}"; do ARGS+=(-r "$r"); done
  "$VENV/bin/python" -m pip install -q "${ARGS[@]}" >&2
  for p in stance_sim stance_controller stance_optimizer stance_eval; do
    "$VENV/bin/python" -m pip install -q --no-deps -e "$ROOT/src/$p" >&2 2>/dev/null || \
      "$VENV/bin/python" -m pip install -q --no-deps -e "$ROOT/src/$p" >&2
  done
  touch "$STAMP"
fi
