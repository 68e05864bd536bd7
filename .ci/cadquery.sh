#!/usr/bin/env bash
# The CadQuery extra in an environment of its own: CadQuery 2.8 needs OCP < 8, so it runs with
# build123d 0.12 on the OCP 7.9.3 they share.  Installs the project from the repo with
# `pip install '.[cadquery,test]'`, then runs the B-rep and CadQuery tests there.
# DQCAD_CADQUERY_VENV=DIR reuses (or creates) a venv at DIR instead of a temporary one.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if [ -n "${DQCAD_CADQUERY_VENV:-}" ]; then
    venv=$DQCAD_CADQUERY_VENV
else
    scratch=$(mktemp -d)
    trap 'rm -rf "$scratch"' EXIT
    venv=$scratch/venv
fi
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "$root[cadquery,test]"

"$venv/bin/python" - <<'PY'
import build123d, cadquery, OCP
print(f"build123d {build123d.__version__}, cadquery {cadquery.__version__}, OCP {OCP.__version__}")
assert OCP.__version__.startswith("7."), OCP.__version__
PY

set +e
"$venv/bin/python" -m pytest -q -p no:cacheprovider tests/kernels/test_cadquery.py tests/kernels/test_brep.py
status=$?
set -e
if [ "$status" -eq 5 ]; then
    echo "pytest collected no CadQuery tests" >&2
    exit 1
fi
exit "$status"
