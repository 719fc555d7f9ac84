"""Checks of user input made before a simulation starts: numbers and output paths.

The number parsers are argparse ``type=`` callables: they raise ``argparse.ArgumentTypeError``
with a short reason, which argparse turns into ``argument --x: <reason>``. ``float("nan")`` and
``float("inf")`` parse, so every parser here also requires a finite value.

:func:`check_output_path` is shared by the CLI and :func:`wbid.walk.run_walk`, so that a
figure or video that cannot be written is reported before minutes of simulation, not after.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib

__all__ = ["finite_float", "positive_float", "nonnegative_float", "positive_int", "check_output_path"]


def finite_float(text: str) -> float:
    """Any finite float (e.g. a signed turning rate)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return x


def positive_float(text: str) -> float:
    """A finite float > 0 (durations, lengths, stiffnesses)."""
    x = finite_float(text)
    if not x > 0.0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return x


def nonnegative_float(text: str) -> float:
    """A finite float >= 0 (margins, dampings, horizons where 0 means "none")."""
    x = finite_float(text)
    if x < 0.0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return x


def _integer(text: str, low: int) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < low:
        raise argparse.ArgumentTypeError(f"must be >= {low}, got {text!r}")
    return n


def positive_int(text: str) -> int:
    """An integer >= 1 (counts)."""
    return _integer(text, 1)


def nonnegative_int(text: str) -> int:
    """An integer >= 0 (seeds)."""
    return _integer(text, 0)


def check_output_path(path, suffixes: tuple[str, ...] | None = None, what: str = "output") -> pathlib.Path:
    """``path`` as a Path, after checking that it can be written: the suffix is one of
    ``suffixes`` (case-insensitive; None: any), it is not a folder, its folder exists and is
    writable, and an existing file there is writable. Raises ValueError (suffix) or
    FileNotFoundError / PermissionError / IsADirectoryError naming ``what`` and the path."""
    p = pathlib.Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ValueError(f"{what} {str(path)!r}: the file name must end in {' or '.join(suffixes)}")
    if p.is_dir():
        raise IsADirectoryError(f"{what} {str(path)!r} is a folder, not a file name")
    folder = p.parent if str(p.parent) else pathlib.Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"{what} {str(path)!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(f"{what} {str(path)!r}: folder {str(folder)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise PermissionError(f"{what} {str(path)!r}: the existing file is not writable")
    return p
