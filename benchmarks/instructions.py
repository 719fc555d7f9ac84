"""A deterministic speed figure: callgrind instructions per control step (issue 14, item 3).

    OMP_NUM_THREADS=1 python benchmarks/instructions.py [--problems hyq_standing,walk_tick]
                                                        [--json benchmarks/instructions.json]

Every problem runs in a child Python process under

    valgrind --tool=callgrind --collect-atstart=no "--toggle-collect=wbid::Controller::step*"

so that only the instructions executed inside ``wbid::Controller::step`` (model update, QP build,
solve, everything it calls) are counted; the Python loop, the nanobind conversions and the
state generation are not. Each problem runs twice, for A and B steps, over the same state
sequence (the first A steps of both runs are identical), and the figure is

    instructions per step = (N_B - N_A) / (B - A)

with N the "Collected" count of callgrind: the first tick's setup cancels out. A = K, B = 2K with K = 200 on HyQ
and 100 on Talos.

What the figure means: the number of x86 instructions the step executes (callgrind's Ir).
It does not depend on the machine's load or on the other processes (unlike the wall times of
bench_step.py), so a change that makes the step do more work shows here even on a busy 2-core
machine. It is not a time: cache misses, branch mispredictions and instruction-level parallelism
are not counted, and it depends on the compiler, the binaries (Pinocchio, the QP solvers) and
glibc's CPU-dispatched routines (memcpy, libm), so compare figures made with the same build
environment. Two runs of the same build give the same counts to the instruction: the children get
a fixed, minimal environment (PATH, HOME, PYTHONPATH, OMP_NUM_THREADS=1, PYTHONHASHSEED=0, no
bytecode written), because the memory layout left by what ran before the step (the environment's
size, Python's imports, even the length of valgrind's own arguments) moves the counts by up to
0.01 % (alignment-dependent paths of memset).

Problems (dt = 1 ms; the states are prescribed, not simulated: the joints sway smoothly,
0.05 rad at 1 Hz with random phases, seed 0, as in bench_hierarchy.py's ``_states``):
  hyq_standing        wbid.problems.hyq_standing("reduced", "auto"): 4 point contacts, CoM +
                      trunk orientation + posture, torque limits.
  hyq_swing           HyQ crawl-like: 3 feet + a swing-foot FrameTask (rh_foot, 5 cm up), all
                      weighted (bench_hierarchy.py ``_hyq(False)``; also the weighted
                      counterpart of hyq_swing_4levels).
  hyq_swing_4levels   the same with strict priorities CoM > swing > trunk > posture
                      (``_hyq(True)``).
  walk_tick           the controller of ``wbid walk --robot hyq`` (WalkController, the CLI's
                      defaults, 1 m): the walk is first simulated natively in MuJoCo in this
                      process, recording what the controller got each tick (state, planner
                      reference); the children replay it through a fresh WalkController
                      (``control`` = set_reference + Controller::step, no MuJoCo under valgrind).
                      A = 1200, B = 2400 ticks: the window is one whole foot step's worth of a
                      crawl (the step lasts 1.2 s: CoM shift 0.5 s, unload 0.1 s, swing 0.5 s,
                      load 0.1 s; the ticks per phase of the window are saved in the JSON), after
                      the 0.5 s initial dwell.
  talos_standing      wbid.problems.talos_standing("reduced", "auto"): two 6D soles, CoM +
                      posture, torque limits.
  talos_sway          the same with the CoM reference moving sideways, y = 2 cm sin(2 pi 0.5 t)
                      (velocity and acceleration fed forward).
  talos_hand          Talos two soles, CoM + left hand + torso orientation + posture, weighted
                      (``_talos(False)``, the weighted counterpart of talos_hand_4levels).
  talos_hand_4levels  the same with strict priorities CoM > hand > torso > posture
                      (``_talos(True)``).
Targets (issue 14), printed beside the figures: hyq_standing <= 90k, walk_tick <= 100k,
talos_standing <= 350k instructions per step.

The figure is the mean over the steps A..B of that state sequence, not of every tick: the
step's cost varies along the sequence; on Talos standing, steps 100-200 cost 533k, steps 200-300
524k and steps 0-100 (first tick included) 484k. So compare figures of the same script version.

The JSON keeps, per problem, the figure, the step counts (A, B), the two raw counts, and
N_A - A x figure ("first_steps_extra": the first tick's setup, plus what the first A states cost
more, or less when negative, than the next ones), with the valgrind version, the date and the
wbid commit. The C++ library measured is whatever is built at the time: the JSON also lists the
C++ files modified in the work tree, if any, and the library's modification time, per problem
too (a problem whose library is rebuilt between its two runs is run again; a warning is
printed and saved when the problems were measured on different builds). The valgrind children
run one at a time; all problems take about 4 minutes on the 2-core machine.
"""

from __future__ import annotations

import argparse
import copy
import datetime
import json
import os
import pathlib
import pickle
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
DT = 1e-3
TOGGLE = "wbid::Controller::step*"
SWAY_AMPLITUDE, SWAY_FREQUENCY = 0.02, 0.5  # talos_sway CoM reference [m], [Hz]
WALK_DISTANCE = 1.0  # the CLI's default

# name: (A, B, target or None, description)
PROBLEMS = {
    "hyq_standing": (200, 400, 90_000, "HyQ standing, 4 feet, weighted"),
    "hyq_swing": (200, 400, None, "HyQ 3 feet + swing-foot task, weighted"),
    "hyq_swing_4levels": (200, 400, None, "HyQ 3 feet + swing, 4 strict levels"),
    "walk_tick": (1200, 2400, 100_000, "wbid walk --robot hyq: WalkController tick"),
    "talos_standing": (100, 200, 350_000, "Talos standing, 2 soles, weighted"),
    "talos_sway": (100, 200, None, "Talos standing, CoM sway 2 cm 0.5 Hz"),
    "talos_hand": (100, 200, None, "Talos CoM + hand + torso + posture, weighted"),
    "talos_hand_4levels": (100, 200, None, "Talos CoM + hand + torso + posture, 4 levels"),
}


# ---------------------------------------------------------------------------- the children
def _prescribed(name: str):
    """(controller, [per-tick callable before the step], states generator factory)."""
    sys.path.insert(0, str(HERE))
    import bench_hierarchy as bh
    from wbid import problems

    before = None
    if name == "hyq_standing":
        robot, ctrl, q0, _ = problems.hyq_standing("reduced", "auto")
    elif name in ("hyq_swing", "hyq_swing_4levels"):
        robot, ctrl, q0, hier = bh._hyq(name.endswith("4levels"))
        assert hier == name.endswith("4levels")
    elif name in ("talos_standing", "talos_sway"):
        robot, ctrl, q0, com = problems.talos_standing("reduced", "auto")
        if name == "talos_sway":
            c0 = np.array(ctrl.state.com)
            w = 2 * np.pi * SWAY_FREQUENCY
            e = np.array([0.0, 1.0, 0.0])

            def sway(k):
                t = k * DT
                com.set_reference(c0 + SWAY_AMPLITUDE * np.sin(w * t) * e,
                                  SWAY_AMPLITUDE * w * np.cos(w * t) * e,
                                  -SWAY_AMPLITUDE * w * w * np.sin(w * t) * e)

            before = sway
    elif name in ("talos_hand", "talos_hand_4levels"):
        robot, ctrl, q0, hier = bh._talos(name.endswith("4levels"))
        assert hier == name.endswith("4levels")
    else:
        raise SystemExit(f"unknown problem {name!r}")
    return robot, ctrl, q0, before, bh._states


def child(name: str, steps: int, replay: str | None) -> None:
    """Runs ``steps`` control steps of ``name`` (under valgrind: only Controller::step counts)."""
    if name == "walk_tick":
        from wbid.robots import load_config
        from wbid.walk_controller import WalkController

        with open(replay, "rb") as f:
            rec = pickle.load(f)
        wc = WalkController(load_config(rec["config"]), rec["urdf_text"], **rec["kwargs"])
        wc.start(*rec["start"])
        dev = 0.0
        for k, (q, v, ref, offset, tau_rec) in enumerate(rec["ticks"][:steps]):
            tau, sol = wc.control(q, v, ref, offset)
            if not sol.ok:
                raise SystemExit(f"walk_tick: tick {k}: {sol.message}")
            dev = max(dev, float(np.max(np.abs(tau - tau_rec))))
        print(json.dumps({"steps": steps, "replay_tau_max_diff": dev}))
        return
    robot, ctrl, q0, before, states = _prescribed(name)
    for k, (q, v) in enumerate(states(robot, q0, steps, np.random.default_rng(0))):
        if before is not None:
            before(k)
        sol = ctrl.step(q, v)
        if not sol.ok:
            raise SystemExit(f"{name}: tick {k}: {sol.message}")
    print(json.dumps({"steps": steps, "tau_last_norm": float(np.linalg.norm(sol.tau))}))


# ---------------------------------------------------------------------------- the walk's record
def record_walk(ticks: int, path: pathlib.Path) -> dict:
    """Simulates ``wbid walk --robot hyq`` natively for ``ticks`` ticks and pickles what its
    WalkController received each tick; returns that record."""
    from wbid.walk import WalkController, run_walk

    made = []

    class Recording(WalkController):
        def __init__(self, config, urdf_text=None, **kwargs):
            super().__init__(config, urdf_text, **kwargs)
            self.rec = {"config": self.config.name, "urdf_text": self.urdf_text, "kwargs": kwargs,
                        "ticks": []}
            made.append(self)

        def start(self, q, v, q_posture=None, heading0=0.0):
            self.rec["start"] = (np.array(q), np.array(v),
                                 None if q_posture is None else np.array(q_posture), heading0)
            return super().start(q, v, q_posture, heading0)

        def control(self, q, v, ref, com_offset=None):
            q, v, ref, off = np.array(q), np.array(v), copy.deepcopy(ref), copy.deepcopy(com_offset)
            tau, sol = super().control(q, v, ref, com_offset)
            self.rec["ticks"].append((q, v, ref, off, tau.copy()))
            return tau, sol

    result = run_walk("hyq", distance=WALK_DISTANCE, max_time=ticks * DT + 0.5 * DT, progress=False,
                      controller_factory=Recording)
    rec = made[-1].rec  # the walk's controller (the first one settled the start)
    if len(rec["ticks"]) < ticks or result.summary["fell"] or result.summary["qp_failures"]:
        raise RuntimeError(f"walk record: {len(rec['ticks'])} ticks, summary {result.summary}")
    with open(path, "wb") as f:
        pickle.dump(rec, f)
    return rec


def _phases(rec: dict, a: int, b: int) -> dict:
    out: dict[str, int] = {}
    for _, _, ref, _, _ in rec["ticks"][a:b]:
        out[ref.phase.kind] = out.get(ref.phase.kind, 0) + 1
    return out


# ---------------------------------------------------------------------------- the parent
def callgrind(name: str, steps: int, tmp: pathlib.Path, replay: str | None) -> tuple[int, dict]:
    out = tmp / f"callgrind.{name}.{steps}"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--collect-atstart=no",
           f"--toggle-collect={TOGGLE}", sys.executable, str(pathlib.Path(__file__).resolve()),
           "--child", name, "--steps", str(steps)]
    if replay:
        cmd += ["--replay", replay]
    p = subprocess.run(cmd, capture_output=True, text=True, env=_child_env(), cwd=REPO)
    m = re.search(r"^==\d+== Collected : (\d+)", p.stderr, re.M)
    if p.returncode != 0 or m is None:
        sys.stderr.write(p.stderr[-3000:])
        raise RuntimeError(f"{name} ({steps} steps): valgrind child failed (exit {p.returncode})")
    out.unlink(missing_ok=True)
    return int(m.group(1)), json.loads(p.stdout.strip().splitlines()[-1])


def _child_env() -> dict:
    """A fixed, minimal environment for the children: their memory layout (hence the
    alignment-dependent paths of memset / memcpy) depends on their environment and on what Python
    did before (importing from source or from bytecode); with the caller's whole environment the
    counts moved by up to 0.01 % between otherwise identical runs. The ROS 2 wheels' start-up hook
    (ros_wheels_bootstrapper.pth, the ros extra) re-executes every Python of the venv with its
    library path: under valgrind the measured process would be the one that exits at once, so the
    children skip it (they need no ROS library)."""
    env = {k: os.environ[k] for k in ("PATH", "HOME", "PYTHONPATH", "VIRTUAL_ENV", "LD_LIBRARY_PATH")
           if k in os.environ}
    return dict(env, OMP_NUM_THREADS="1", PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1", LANG="C.UTF-8",
                _ROS_WHEELS_BOOTSTRAP_COMPLETE="1")


def _git(*args) -> str:
    return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True).stdout.rstrip("\n")


def _libwbid(paths=None) -> dict:
    """{path: modification time} of the wbid libraries this process loaded (or of ``paths``)."""
    if paths is None:
        import wbid  # noqa: F401  (loads libwbid)

        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "libwbid" in line or "_wbid" in line}
    info = {}
    for p in sorted(paths):
        st = os.stat(p)
        info[os.path.relpath(p, REPO) if p.startswith(str(REPO)) else p] = datetime.datetime.fromtimestamp(
            st.st_mtime).isoformat(timespec="seconds")
    return info


def _fmt(n: float) -> str:
    return f"{n / 1000:,.1f}k"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default=",".join(PROBLEMS),
                    help=f"comma-separated subset of: {', '.join(PROBLEMS)}")
    ap.add_argument("--json", default=str(HERE / "instructions.json"), help="output file ('' for none)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--replay", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child, args.steps, args.replay)
        return
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (Debian: apt install valgrind)")

    names = [n.strip() for n in args.problems.split(",") if n.strip()]
    unknown = [n for n in names if n not in PROBLEMS]
    if unknown:
        ap.error(f"unknown problem(s) {', '.join(unknown)}; choose from {', '.join(PROBLEMS)}")
    version = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    t_all = time.perf_counter()
    results = {
        "valgrind": version,
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "commit": _git("rev-parse", "--short", "HEAD"),
        "modified_cpp_files": [line[3:] for line in _git("status", "--porcelain", "--", "src", "include",
                                                         "bindings", "CMakeLists.txt").splitlines()],
        "libwbid_built": _libwbid(),
        "python": sys.version.split()[0],
        "toggle_collect": TOGGLE,
        "figure": "(N_B - N_A) / (B - A): callgrind instructions (Ir) inside wbid::Controller::step "
                  "per step, the mean over steps A..B (the first A steps, first tick's setup included, "
                  "left out)",
        "problems": {},
    }
    lib_paths = {str((REPO / p) if not os.path.isabs(p) else p) for p in results["libwbid_built"]}
    print(f"{version}, wbid {results['commit']}"
          + (" + modified C++ files" if results["modified_cpp_files"] else "")
          + "; instructions per step = (N_B - N_A) / (B - A); ! above the issue-14 target")
    print(f"{'problem':20s} {'instr/step':>11s} {'target':>8s} {'steps A,B':>10s} {'1st ticks extra':>16s} {'wall':>6s}")
    with tempfile.TemporaryDirectory(prefix="wbid-instr-") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        for name in names:
            a, b, target, desc = PROBLEMS[name]
            t0 = time.perf_counter()
            replay, extra = None, {}
            if name == "walk_tick":
                replay = str(tmp / "walk.pkl")
                rec = record_walk(b, pathlib.Path(replay))
                extra["window_phase_ticks"] = _phases(rec, a, b)
                extra["walk"] = f"run_walk('hyq', distance={WALK_DISTANCE}) defaults, ticks {a}-{b} of the walk"
            for _ in range(2):  # the two runs must use the same build of the library
                built = _libwbid(lib_paths)
                na, ca = callgrind(name, a, tmp, replay)
                nb, cb = callgrind(name, b, tmp, replay)
                if _libwbid(lib_paths) == built:
                    break
                print(f"{name}: the wbid library was rebuilt meanwhile, again", flush=True)
            else:
                extra["warning"] = "the wbid library was rebuilt during both attempts: N_A, N_B may mix builds"
            extra["library_built"] = max(built.values())
            per = (nb - na) / (b - a)
            wall = time.perf_counter() - t0
            if name == "walk_tick":
                extra["replay_tau_max_diff"] = max(ca["replay_tau_max_diff"], cb["replay_tau_max_diff"])
            r = {"description": desc, "instructions_per_step": round(per), "steps": [a, b],
                 "collected": [na, nb], "first_steps_extra": round(na - a * per), "target": target,
                 "meets_target": None if target is None else per <= target, "wall_s": round(wall, 1), **extra}
            results["problems"][name] = r
            tgt = "" if target is None else f"<={target // 1000}k" + ("" if per <= target else " !")
            print(f"{name:20s} {_fmt(per):>11s} {tgt:>8s} {f'{a},{b}':>10s} {_fmt(r['first_steps_extra']):>16s}"
                  f" {wall:5.0f}s", flush=True)
    results["total_wall_s"] = round(time.perf_counter() - t_all, 1)
    builds = sorted({r["library_built"] for r in results["problems"].values()})
    if len(builds) > 1 or any("warning" in r for r in results["problems"].values()):
        results["warning"] = ("the wbid library was rebuilt during the run: the problems were measured on "
                              f"different builds ({', '.join(builds)}; see each problem's library_built)")
        print(f"WARNING: {results['warning']}")
    print(f"total {results['total_wall_s']:.0f} s")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
            f.write("\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
