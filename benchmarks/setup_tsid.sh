#!/usr/bin/env bash
# A venv with TSID 1.10 for benchmarks/compare_tsid.py, kept apart from wbid's (.venv), with
# wbid's installed package visible in it (a .pth link, no rebuild). Usage, from the repository:
#   bash scripts/setup                      # wbid's .venv first
#   bash benchmarks/setup_tsid.sh [DIR]     # DIR: the TSID venv (default: $TSID_VENV or ../tsid-venv)
#   DIR/bin/python benchmarks/compare_tsid.py
# Why the steps (benchmarks/README.md): the PyPI tsid 1.10 wheel aborts with pin 4.1 (its bindings
# were built against another Pinocchio), so the bindings are built from the sdist against the
# libtsid 1.10 C++ wheel and pin 4.1: one compile job, tests off, no build isolation. From a fresh
# machine this takes ≈ 15 minutes (pip caches the built wheel: seconds on the same machine later).
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$PWD"
venv="${1:-${TSID_VENV:-$repo/../tsid-venv}}"
[ -x .venv/bin/python ] || { echo "run bash scripts/setup first (wbid's .venv)" >&2; exit 2; }
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
# Build and runtime dependencies, all wheels (cmake comes with cmeel[build]).
"$venv/bin/python" -m pip install -q "pin==4.1.0" "libtsid[build]==1.10.0" "eiquadprog[build]" "cmeel[build]" \
  "cmeel-boost~=1.90.0" jrl-cmakemodules scipy example-robot-data
# The bindings from the sdist: one job, no test run, no build isolation (an isolated build failed).
CMEEL_JOBS=1 CMEEL_RUN_TESTS=OFF nice -n 10 "$venv/bin/python" -m pip install -q --no-build-isolation --no-deps \
  --no-binary tsid "tsid==1.10.0"
# wbid's installed package, seen through a folder of its own on the venv's path: its extension's
# RUNPATH ($ORIGIN/../cmeel.prefix/lib) resolves through the link to wbid's own libraries.
site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
wbid_pkg="$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/wbid"
mkdir -p "$venv/wbid-link"
ln -sfn "$wbid_pkg" "$venv/wbid-link/wbid"
echo "$venv/wbid-link" > "$site/wbid-link.pth"
cd /tmp && OMP_NUM_THREADS=1 "$venv/bin/python" -c "import tsid, wbid, pinocchio; print('tsid', tsid.__version__ if hasattr(tsid, '__version__') else '1.10', 'wbid ok, pinocchio', pinocchio.__version__)"
