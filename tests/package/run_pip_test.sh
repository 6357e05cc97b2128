#!/usr/bin/env bash
# `pip install .` and the Python examples against what it installed (ctest python_pip_examples):
# a fresh venv (with the system's numpy and setuptools: no index is reached), pip builds the module
# through setup.py from the build tree ctest runs in (GEOSPH_BUILD_DIR: only geosph_python is
# built, already up to date), then each examples/python/*.py runs with the venv's Python from
# outside the source and build trees, with no PYTHONPATH: the module must come from the install.
# Usage: run_pip_test.sh SOURCE_DIR BUILD_DIR WORK_DIR PYTHON
set -euo pipefail
src=$1 build=$2 work=$3 python=$4
rm -rf "$work"
mkdir -p "$work"
"$python" -m venv --system-site-packages "$work/venv"
(cd "$src" && GEOSPH_BUILD_DIR=$build GEOSPH_JOBS=1 "$work/venv/bin/python" -m pip install --no-build-isolation --no-deps \
   --no-index --quiet .)
cd "$work"
unset PYTHONPATH
where=$("$work/venv/bin/python" -c "import geosph; print(geosph.__file__)")
case $where in
  "$work/venv/"*) echo "geosph imported from the install: $where" ;;
  *) echo "run_pip_test: geosph came from $where, not from the venv" >&2; exit 1 ;;
esac
for example in "$src"/examples/python/*.py; do
  echo "== $(basename "$example")"
  "$work/venv/bin/python" "$example"
done
