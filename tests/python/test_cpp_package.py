"""C++ users: the installed package provides find_package(wbid); the examples build and run, and
the C++ twins of examples/arm_reach.py and quadruped_stand.py print what Pinocchio confirms (the
checks of test_examples.py)."""

import pathlib
import shutil
import subprocess
import sys

import pytest

from script_output import parse
from test_examples import check_arm, check_quadruped
from wbid.loading import robots_dir

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    """examples/cpp configured against the installed package and built once (-j2)."""
    if shutil.which("cmake") is None:
        pytest.skip("needs cmake")
    prefix = subprocess.run([sys.executable, "-m", "wbid", "--cmake-prefix-path"], check=True,
                            capture_output=True, text=True).stdout.strip()
    build = tmp_path_factory.mktemp("cpp_examples") / "build"
    subprocess.run(["cmake", "-S", str(ROOT / "examples" / "cpp"), "-B", str(build),
                    "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}"],
                   check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, capture_output=True)
    return build


def _run(build, name, *args):
    return subprocess.run([str(build / name), str(robots_dir()), *args], check=True,
                          capture_output=True, text=True, timeout=60).stdout


def test_cpp_example_builds_with_find_package(build):
    out = _run(build, "stand_hyq")
    assert "tau = " in out
    total = float(out.split("sum Fz = ")[1].split()[0])
    weight = float(out.split("m g = ")[1].split()[0])
    assert abs(total - weight) < 1e-3 * weight


def test_cpp_arm_reach(build):
    check_arm(parse(_run(build, "arm_reach", "--quick")))


def test_cpp_quadruped_shift(build):
    check_quadruped(parse(_run(build, "quadruped_shift", "--quick")))


@pytest.mark.parametrize("mode, com_max, feet_max", [([], 1e-2, 5e-3), (["--priorities"], 1e-3, 1e-3)],
                         ids=["weighted", "priorities"])
def test_cpp_control_loop(build, mode, com_max, feet_max):
    """The fixed-rate loop runs its 2 s (2000 ticks, 6 contact switches) without a failed step,
    the CoM on its reference (strict priorities: 10 times closer), the feet back where they
    started; it prints its timing distribution (a figure, not asserted)."""
    out = _run(build, "control_loop", "--quick", *mode)
    values = parse(out)
    assert values["ticks"] == 2000 and values["failures"] == 0
    assert values["contact_switches"] == 6
    assert values["com_error_max"] < com_max  # measured: 4.0 mm weighted, 0.28 mm with priorities
    assert values["feet_drift"] < feet_max  # 2.0 mm, 0.09 mm
    for line in ("step (Solution::timings.total): median", "call (wall time of step()): median",
                 "tick start lateness: median"):
        assert line in out
