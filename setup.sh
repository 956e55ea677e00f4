#!/usr/bin/env bash
# Create .venv (Python 3.11), install the pinned dependencies and fwt itself (editable).
# Idempotent: a second run only checks that everything is installed.
set -euo pipefail
cd "$(dirname "$0")"
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3
if [ ! -x .venv/bin/python ]; then
  if ! "$PY" -m venv .venv 2>/dev/null; then
    # Debian's python3 without python3-venv has no ensurepip: make the venv without pip and
    # bootstrap pip from its wheel (fetched from PyPI by the system pip).
    rm -rf .venv
    "$PY" -m venv --without-pip .venv
    tmp=$(mktemp -d)
    "$PY" -m pip download --disable-pip-version-check -q --no-deps -d "$tmp" pip
    .venv/bin/python "$(ls "$tmp"/pip-*.whl)/pip" install -q --no-index "$(ls "$tmp"/pip-*.whl)"
    rm -rf "$tmp"
  fi
fi
stamp=.venv/.fwt-installed
if [ ! -f "$stamp" ] || [ requirements.txt -nt "$stamp" ] || [ setup.py -nt "$stamp" ] || [ setup.sh -nt "$stamp" ]; then
  # The machine's pip configuration warns about absent local indexes; keep the log readable.
  .venv/bin/python -m pip install --disable-pip-version-check -q -r requirements.txt 2>&1 \
    | { grep -v '^WARNING: Location' || true; }
  # ROSCO (NREL, Apache-2.0): only its DISCON library and example parameter files are used (the
  # controller_discon node, fwt run --controller discon); --no-deps keeps its Python toolbox's
  # dependencies (openfast_io, ...) out of the venv. Pinned; cp311 manylinux_2_28 x86_64 wheel.
  .venv/bin/python -m pip install --disable-pip-version-check -q --no-deps rosco==2.10.6 2>&1 \
    | { grep -v '^WARNING: Location' || true; }
  # weio (writes .outb) and openfast-io (reads it back in the tests): only their OpenFAST output modules are
  # used, which need numpy and pandas; --no-deps keeps their other formats' dependencies (pyarrow, xarray, nptdms,
  # openpyxl, deepdiff) out of the venv. Pinned, pure-Python wheels (requirements.txt says why).
  .venv/bin/python -m pip install --disable-pip-version-check -q --no-deps weio==2.0.0 openfast-io==5.0.0 2>&1 \
    | { grep -v '^WARNING: Location' || true; }
  # Capytaine (the panel method of fwt import-openfast's added mass, requirements.txt says why): --no-deps because
  # its metadata caps pandas < 3 while fwt pins pandas 3 (the solver fwt calls does not need pandas < 3; its imports
  # xarray and rich are pinned in requirements.txt). Pinned; cp311 manylinux_2_28 x86_64 wheel.
  .venv/bin/python -m pip install --disable-pip-version-check -q --no-deps capytaine==3.0.0 2>&1 \
    | { grep -v '^WARNING: Location' || true; }
  .venv/bin/python -m pip install --disable-pip-version-check -q --no-deps -e . 2>&1 \
    | { grep -v '^WARNING: Location' || true; }
  .venv/bin/python -c 'import fwt_sim, rclpy, rosbags, numba, weio.fast_output_file, openfast_io.FAST_output_reader, pCrunch, capytaine' # fails loudly if an install failed
  touch "$stamp"
fi
# Byte code of fwt's own modules (an editable install has none, and with PYTHONDONTWRITEBYTECODE=1 every process
# would compile them again: about 0.1 s of the start-up of `fwt simulate`, bench/README.md). Up-to-date files
# are skipped; a source edited later is compiled in memory until the next run of this script.
.venv/bin/python -m compileall -q -j 0 fwt_cli fwt_compose fwt_config fwt_controller fwt_env fwt_ros fwt_sim \
  fwt_studies >/dev/null
