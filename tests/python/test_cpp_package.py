"""C++ users: the installed package provides find_package(wbid); the example builds and runs."""

import pathlib
import shutil
import subprocess
import sys

import pytest

from wbid.loading import robots_dir

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
def test_cpp_example_builds_with_find_package(tmp_path):
    prefix = subprocess.run([sys.executable, "-m", "wbid", "--cmake-prefix-path"], check=True,
                            capture_output=True, text=True).stdout.strip()
    build = tmp_path / "build"
    subprocess.run(["cmake", "-S", str(ROOT / "examples" / "cpp"), "-B", str(build),
                    "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}"],
                   check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, capture_output=True)
    out = subprocess.run([str(build / "stand_hyq"), str(robots_dir())], check=True,
                         capture_output=True, text=True).stdout
    assert "tau = " in out
    total = float(out.split("sum Fz = ")[1].split()[0])
    weight = float(out.split("m g = ")[1].split()[0])
    assert abs(total - weight) < 1e-3 * weight
