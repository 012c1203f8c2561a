#!/usr/bin/env bash
# Installs matplotlib and numpy from PyPI into paper/.venv if missing, then runs make_figures.py with the
# given arguments (see its --help). Example, after `softinv paper --out paper-out`:
#   paper/make_figures.sh --paper-out paper-out --bench bench.json --runs runs/circular runs/trunk-cup
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -x "$here/.venv/bin/python" ]; then
  python3 -m venv "$here/.venv"
  "$here/.venv/bin/pip" install -q -r "$here/requirements.txt"
fi
exec "$here/.venv/bin/python" "$here/make_figures.py" "$@"
