"""The CLI never crashes and never lies: bad input is one ``wbid: error:`` line and exit code 2
before anything is simulated; a run's exit code is its verdict (0 ok, 1 failed checks).

Every CLI case runs ``python -m wbid`` in its own process, so a crash fails the case (not the
test run) and the exit code is the real one: forked (cli_fork_server.py) from one process that
has imported wbid's CLI (and printed nothing doing so), each case leaving through the
interpreter's own exit; a fresh interpreter per case cost ≈ 0.6 s each, ≈ 35 s in all. A few
cases also run in a fresh ``python -m wbid`` and must give the same (test_fork_server_...).
Validation cases take a few ms each; the few simulating ones are short (0.2 s stands, a 4-step
Solo12 walk).
"""

import importlib.util
import json
import os
import pathlib
import subprocess
import sys
import tomllib

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("wbid._wbid")

_SRC = pathlib.Path(importlib.util.find_spec("wbid").origin).resolve().parents[1]
_FORK_SERVER = pathlib.Path(__file__).with_name("cli_fork_server.py")
_server = None


def _env():
    """This interpreter's environment, the folder holding the imported wbid first on PYTHONPATH
    (works from the source tree and from an install)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(_SRC)] + [p for p in [env.get("PYTHONPATH")] if p])
    env.setdefault("MUJOCO_GL", "egl")
    return env


def run_cli_fresh(*args, timeout=600):
    """``python -m wbid *args`` in a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "wbid", *map(str, args)], capture_output=True,
                          text=True, env=_env(), timeout=timeout)


@pytest.fixture(scope="module", autouse=True)
def fork_server():
    """The fork server of this module's run_cli calls, stopped at the end."""
    yield
    global _server
    if _server is not None:
        _server.stdin.close()
        _server.wait(timeout=60)
        _server = None


def run_cli(*args, timeout=600):
    """``python -m wbid *args`` in a process of its own forked by cli_fork_server.py (started at
    the first call); a ``subprocess.CompletedProcess`` as ``run_cli_fresh`` gives."""
    global _server
    if _server is None:
        _server = subprocess.Popen([sys.executable, str(_FORK_SERVER)], stdin=subprocess.PIPE,
                                   stdout=subprocess.PIPE, text=True, env=_env())
        ready = _server.stdout.readline()
        assert ready, f"the fork server did not start (return code {_server.wait()})"
        assert json.loads(ready) == {"stdout": "", "stderr": ""}, f"importing wbid's CLI printed: {ready}"
    argv = [str(a) for a in args]
    _server.stdin.write(json.dumps({"args": argv, "timeout": timeout}) + "\n")
    _server.stdin.flush()
    answer = _server.stdout.readline()
    assert answer, f"the fork server died (return code {_server.wait()})"
    r = json.loads(answer)
    return subprocess.CompletedProcess([sys.executable, "-m", "wbid", *argv], r["returncode"], r["stdout"],
                                       r["stderr"])


def assert_usage_error(r, *words):
    """Exit 2, one ``wbid: error:`` line naming ``words``, no traceback, nothing simulated."""
    assert r.returncode == 2, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wbid: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert "verdict" not in r.stdout  # no summary: the simulation did not run
    return lines[0]


def write_toml(path, data: dict) -> pathlib.Path:
    """Minimal TOML writer (strings, numbers, booleans, string lists, one level of tables)."""
    def val(v):
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    top = [f"{k} = {val(v)}" for k, v in data.items() if not isinstance(v, dict)]
    tables = [f"\n[{k}]\n" + "\n".join(f"{kk} = {val(vv)}" for kk, vv in v.items())
              for k, v in data.items() if isinstance(v, dict)]
    path = pathlib.Path(path)
    path.write_text("\n".join(top) + "\n" + "\n".join(tables) + "\n")
    return path


def bundled_config(name: str) -> dict:
    from wbid.robots import CONFIG_DIR

    with open(CONFIG_DIR / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


# ------------------------------------------------------------------------------------------------
# Usage errors: exit 2, one line, before simulating
# ------------------------------------------------------------------------------------------------

BAD_OPTIONS = [
    (["stand", "--duration", "-1"], "--duration"),
    (["stand", "--duration", "0"], "--duration"),
    (["stand", "--duration", "nan"], "--duration"),
    (["stand", "--duration", "inf"], "--duration"),
    (["walk", "--distance", "-1"], "--distance"),
    (["walk", "--distance", "0"], "--distance"),
    (["walk", "--distance", "inf"], "--distance"),
    (["walk", "--steps", "-4"], "--steps"),
    (["walk", "--steps", "0"], "--steps"),
    (["walk", "--steps", "2.5"], "--steps"),
    (["walk", "--step-length", "nan"], "--step-length"),
    (["walk", "--step-length", "-0.1"], "--step-length"),
    (["walk", "--step-height", "-0.01"], "--step-height"),
    (["walk", "--swing-duration", "0"], "--swing-duration"),
    (["walk", "--com-shift-duration", "-1"], "--com-shift-duration"),
    (["walk", "--com-margin", "-0.01"], "--com-margin"),
    (["walk", "--com-margin", "inf"], "--com-margin"),
    (["walk", "--yaw-rate", "nan"], "--yaw-rate"),
    (["walk", "--yaw-rate", "-inf"], "--yaw-rate"),
    (["walk", "--stiffness", "-1e4"], "--stiffness"),
    (["walk", "--stiffness", "0"], "--stiffness"),
    (["walk", "--damping", "-1"], "--damping"),
    (["walk", "--damping", "nan"], "--damping"),
    (["walk", "--model-stiffness-scale", "0"], "--model-stiffness-scale"),
    (["walk", "--contact-horizon", "-0.02"], "--contact-horizon"),
    (["walk", "--solver", "nosuch"], "--solver"),
    (["walk", "--robot", "nosuch"], "nosuch"),
    (["stand", "--robot", "nosuch"], "nosuch"),
    (["walk", "--robot", "solo12", "--com-margin", "0.5"], "margin"),  # infeasible gait
    (["walk", "--distance", "1e6"], "--distance"),  # days of simulation, logs filling the memory
    (["walk", "--steps", "1000000000"], "--steps"),
    (["stand", "--duration", "1e6"], "--duration"),
    (["walk", "--robot", "ur5"], "does not walk"),  # an arm
    (["walk", "--robot", "talos", "--estimator", "ekf"], "point-foot"),
    (["walk", "--robot", "g1", "--terrain", "soft"], "point feet"),
    (["reach", "--robot", "hyq"], "hand_frames"),
    (["reach", "--robot", "talos", "--hand", "nosuch"], "nosuch"),
    (["reach", "--target", "1", "nan", "0"], "--target"),
    (["reach", "--plot", "x.jpg"], "--plot"),
    (["stand", "--robot", "ur5"], "nothing to balance"),  # an arm
    (["reach", "--robot", "ur5", "--compare"], "--compare"),
    (["reach", "--robot", "talos", "--space", "joint"], "--space joint"),
    ([], "command"),
]


@pytest.mark.parametrize("argv, word", BAD_OPTIONS, ids=[" ".join(a) or "no-command" for a, _ in BAD_OPTIONS])
def test_bad_option_is_one_line_exit_2(argv, word):
    assert_usage_error(run_cli(*argv), word)


def test_plot_path_checked_before_simulating(tmp_path):
    missing = tmp_path / "no" / "such" / "walk.png"
    assert_usage_error(run_cli("walk", "--plot", missing), "--plot", "does not exist")
    assert_usage_error(run_cli("walk", "--plot", tmp_path / "walk.jpg"), "--plot", ".png")
    assert_usage_error(run_cli("walk", "--plot", tmp_path / "walk"), "--plot", ".png")
    folder = tmp_path / "figure.png"
    folder.mkdir()
    assert_usage_error(run_cli("walk", "--plot", folder), "--plot", "folder")


def test_video_path_checked_before_simulating(tmp_path):
    line = assert_usage_error(run_cli("walk", "--video", tmp_path / "no" / "walk.mp4"), "--video", "does not exist")
    assert ".gif" not in line  # the old fallback renamed the missing path to a .gif
    assert_usage_error(run_cli("walk", "--video", tmp_path / "walk.avi"), "--video", ".mp4")


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes anywhere")
def test_unwritable_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert_usage_error(run_cli("walk", "--plot", ro / "w.png"), "not writable")
    finally:
        ro.chmod(0o700)


def test_config_file_errors(tmp_path):
    assert_usage_error(run_cli("stand", "--robot", tmp_path / "missing.toml"), "not found")
    broken = tmp_path / "broken.toml"
    broken.write_text("name = \n[gait\n")
    assert_usage_error(run_cli("stand", "--robot", broken), str(broken))
    data = bundled_config("solo12")
    data["checks"] = {"max_com_err": 0.01}  # misspelt key
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "typo.toml", data)),
                       "unknown", "max_com_err")
    data["checks"] = {"max_foot_slip": -1.0}
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "neg.toml", data)), "max_foot_slip")
    data.pop("checks")
    data["controller"] = {"kp_comm": 1.0}
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "gains.toml", data)), "kp_comm")
    del data["controller"]
    frames = data.pop("foot_frames")
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "nofeet.toml", data)), "foot_frames")
    data["foot_frames"] = frames[:3] + ["NO_FOOT"]
    assert_usage_error(run_cli("walk", "--robot", write_toml(tmp_path / "frame.toml", data)), "NO_FOOT")
    data["foot_frames"], data["trunk_link"] = frames, "no_trunk"
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "trunk.toml", data)), "no_trunk")
    data["trunk_link"], data["reference"] = bundled_config("solo12")["trunk_link"], "sitting_on_the_moon"
    assert_usage_error(run_cli("stand", "--robot", write_toml(tmp_path / "ref.toml", data)), "sitting_on_the_moon")


def test_debug_shows_the_traceback():
    r = run_cli("walk", "--robot", "nosuch", "--debug")
    assert r.returncode != 0 and "Traceback" in r.stderr and "nosuch" in r.stderr
    r = run_cli("--debug", "stand", "--robot", "nosuch")
    assert r.returncode != 0 and "Traceback" in r.stderr


def test_help_exits_0():
    r = run_cli("walk", "--help")
    assert r.returncode == 0 and "--debug" in r.stdout and r.stderr == ""


@pytest.mark.parametrize("argv", [["walk", "--help"], ["walk", "--distance", "-1"], ["stand", "--robot", "nosuch"],
                                  ["walk", "--robot", "nosuch", "--debug"], ["--cmake-prefix-path"]])
def test_fork_server_answers_as_a_fresh_interpreter(argv):
    """The harness itself: a forked case gives a fresh ``python -m wbid``'s exit code and output
    (the traceback of --debug aside, whose first and last lines only are compared)."""
    forked, fresh = run_cli(*argv), run_cli_fresh(*argv)
    assert (forked.returncode, forked.stdout) == (fresh.returncode, fresh.stdout)
    if "--debug" in argv:
        assert forked.stderr.splitlines()[0] == fresh.stderr.splitlines()[0] == "Traceback (most recent call last):"
        assert forked.stderr.splitlines()[-1] == fresh.stderr.splitlines()[-1]
    else:
        assert forked.stderr == fresh.stderr


def test_fork_server_reports_a_killed_case():
    """A case killed by a signal (here its timeout's SIGALRM, as a segfault's SIGSEGV) is a
    non-zero return code, and the next case runs."""
    import signal

    r = run_cli("stand", "--robot", "solo12", "--duration", "10", timeout=1)
    assert r.returncode == -signal.SIGALRM, (r.returncode, r.stderr[-2000:])
    assert run_cli("walk", "--help").returncode == 0


# ------------------------------------------------------------------------------------------------
# Honest exit codes: the verdict
# ------------------------------------------------------------------------------------------------


def test_stand_ok_exit_0():
    r = run_cli("stand", "--robot", "solo12", "--duration", "0.2")
    assert r.returncode == 0, (r.stdout[-3000:], r.stderr[-3000:])
    assert r.stdout.rstrip().splitlines()[-1] == "verdict: ok"
    assert "checks: no fall" in r.stdout and "tau_saturated_fraction" in r.stdout
    assert "Traceback" not in r.stderr


def test_reach_compare_writes_both_summaries_and_the_figure(tmp_path):
    r = run_cli("reach", "--robot", "g1", "--duration", "0.1", "--compare", "--plot", tmp_path / "r.png")
    assert r.returncode == 0, (r.stdout[-3000:], r.stderr[-3000:])
    assert "g1 reach (weights)" in r.stdout and "g1 reach (priorities)" in r.stdout
    assert "hand_err_final" in r.stdout and (tmp_path / "r.png").stat().st_size > 10_000


def test_stand_failing_its_checks_exits_1(tmp_path):
    """The same stand judged by impossible thresholds: exit 1 and the reasons in the verdict."""
    data = bundled_config("solo12")
    data["checks"] = {"max_com_drift": 1e-9, "max_foot_slip": 1e-12}
    r = run_cli("stand", "--robot", write_toml(tmp_path / "strict.toml", data), "--duration", "0.2")
    assert r.returncode == 1, (r.stdout[-3000:], r.stderr[-3000:])
    verdict = r.stdout.rstrip().splitlines()[-1]
    assert verdict.startswith("verdict: FAILED (") and "com_drift" in verdict and "foot_slip_max" in verdict
    assert "Traceback" not in r.stderr


def test_walk_that_falls_short_exits_1(tmp_path):
    """A genuinely bad walk (Solo12 told to swing its feet in 30 ms: they slip, the base lags)
    must not exit 0; a figure is still written after the summary."""
    png = tmp_path / "bad.png"
    r = run_cli("walk", "--robot", "solo12", "--steps", "4", "--swing-duration", "0.03",
                "--com-shift-duration", "0.05", "--no-progress", "--plot", png)
    assert r.returncode == 1, (r.stdout[-3000:], r.stderr[-3000:])
    assert "verdict: FAILED (" in r.stdout and "distance" in r.stdout.split("verdict:")[-1]
    assert "Traceback" not in r.stderr
    assert png.stat().st_size > 10_000 and f"figure: {png}" in r.stdout


# ------------------------------------------------------------------------------------------------
# Python API: the same checks, early argument errors
# ------------------------------------------------------------------------------------------------


def test_run_functions_refuse_bad_arguments_before_simulating(tmp_path):
    from wbid.walk import run_stand, run_walk

    for bad in (-1.0, 0.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="duration"):
            run_stand("solo12", duration=bad, verbose=False)
    with pytest.raises(ValueError, match="distance"):
        run_walk("solo12", distance=float("nan"), progress=False)
    with pytest.raises(ValueError, match="steps"):
        run_walk("solo12", steps=-4, progress=False)
    with pytest.raises(FileNotFoundError, match="plot"):
        run_walk("solo12", plot=tmp_path / "no" / "w.png", progress=False)
    with pytest.raises(FileNotFoundError, match="video"):
        run_walk("solo12", video=tmp_path / "no" / "w.mp4", progress=False)


def test_soft_options_refuse_bad_values():
    import argparse

    from wbid.soft.options import soft_options

    assert soft_options(argparse.Namespace())["stiffness"] == 1e4
    for key, bad in (("stiffness", -1.0), ("damping", float("nan")), ("contact_horizon", -0.1),
                     ("terrain", "mud")):
        with pytest.raises(ValueError, match=key):
            soft_options(argparse.Namespace(**{key: bad}))
