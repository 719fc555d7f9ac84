"""The examples' and the tutorial's scripts run in a subprocess; what they print as
"name = value  # comment" lines (values: JSON numbers or lists), read back as numpy arrays."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def parse(text: str) -> dict:
    """The "name = value  # comment" lines of a script's output, values as floats or arrays."""
    out = {}
    for line in text.splitlines():
        line = line.split("#")[0]
        if " = " in line:
            name, value = line.split(" = ", 1)
            out[name.strip()] = np.array(json.loads(value), dtype=float)
    return out


def run_script(relative_path: str, *args: str, timeout: float = 300) -> dict:
    """Runs ROOT/relative_path with this Python and args; its parsed output (fails on an error)."""
    proc = subprocess.run([sys.executable, str(ROOT / relative_path), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return parse(proc.stdout)
