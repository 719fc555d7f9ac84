"""Test setup: make the pure-Python wbid package importable from the source tree.

The source folder is only added when ``wbid`` is not importable already (e.g. not installed);
``find_spec`` does not execute ``wbid/__init__.py`` (which may need the compiled extension).
"""

import importlib.util
import os
import pathlib
import sys

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco

_PYTHON_DIR = pathlib.Path(__file__).resolve().parents[2] / "python"
if importlib.util.find_spec("wbid") is None:
    sys.path.insert(0, str(_PYTHON_DIR))
