"""Command line: ``wbid walk`` (simulated crawl), ``wbid trot`` (a dynamic gait under a convex
MPC, :mod:`wbid.trot_cli`), ``wbid stand`` (standing balance) and ``wbid reach`` (a hand reaching
while balancing).

    wbid walk --robot hyq --distance 2 --plot walk.png --video walk.mp4
    wbid trot --robot go2 --speed 1.0 --distance 10
    wbid walk --robot go2 --distance 0.5 --formulation full --solver eiquadprog --com-level force
    wbid stand --robot solo12 --duration 2
    wbid reach --robot talos --target 1.2 0 0.1 --compare --plot reach.png

``python -m wbid walk ...`` is the same. Every option, the robot config and the output paths
are checked before the simulation starts; an error is one line on stderr
(``wbid: error: ...``), with the Python traceback only under ``--debug``.

The summary ends with the run's verdict against the robot config's ``[checks]`` thresholds
(:mod:`wbid.checks`): ``verdict: ok`` or ``verdict: FAILED (<failed checks>)``.

Exit codes:
    0  the run passed its checks;
    1  the run failed its checks (fell, fell short of the planned distance, CoM error, foot slip
       or torque saturation beyond the thresholds, a failed QP), or it could not complete (an
       error during the simulation or while writing the figure / video);
    2  usage or configuration error (bad option value, unwritable or misnamed output path,
       missing or invalid robot config, infeasible gait): nothing was simulated.
(130 when interrupted with Ctrl-C.)
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from .validation import (check_output_path, finite_float, nonnegative_float, nonnegative_int, positive_float,
                         positive_int)

__all__ = ["main", "build_parser", "UsageError", "EXIT_OK", "EXIT_FAILED", "EXIT_USAGE"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

# Longest simulation the CLI accepts (s): the logs of every 1 ms tick are kept in memory, so a
# mistyped --distance 1e6 must be refused, not fill the memory after hours.
MAX_SIMULATED_SECONDS = 1000.0


class UsageError(Exception):
    """A bad option, path or config found before simulating (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``wbid: error: <message>`` (argparse prints the whole
    usage block first, which buries the message)."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"wbid: error: {message} (see '{self.prog} --help')\n")


def _solver_choices():
    from ._wbid import available_solvers, default_solver

    return available_solvers(), default_solver()


def build_parser() -> argparse.ArgumentParser:
    from .robots import available_configs

    robots = available_configs()
    solvers, default_solver = _solver_choices()
    p = _Parser(prog="wbid", description="wbid whole-body inverse dynamics demos (MuJoCo)",
                epilog="exit codes: 0 run passed its checks, 1 run failed them, 2 usage/config error")
    p.add_argument("--debug", action="store_true", help="show Python tracebacks on errors")
    # The sub-commands accept --debug too; SUPPRESS keeps the top-level value when absent.
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show Python tracebacks on errors")
    sub = p.add_subparsers(dest="command", required=True)

    w = sub.add_parser("walk", parents=[common],
                       help="walk on flat ground in MuJoCo: a quadruped's crawl, a biped's ZMP walk (two soles)")
    w.add_argument("--robot", default="hyq", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    g = w.add_mutually_exclusive_group()
    g.add_argument("--distance", type=positive_float, default=None, help="distance to walk (m, > 0, default 1)")
    g.add_argument("--steps", type=positive_int, default=None,
                   help="number of foot steps (>= 1; a crawl rounds them up to whole gait cycles of 4)")
    w.add_argument("--formulation", choices=["reduced", "full"], default="reduced")
    w.add_argument("--solver", choices=solvers, default=default_solver)
    w.add_argument("--com-level", choices=["acceleration", "force"], default="acceleration",
                   help="CoM task on accelerations (CoMTask) or on contact forces (CoMForceTask)")
    w.add_argument("--step-length", type=positive_float, default=None, help="m per gait cycle (a biped: the path's advance per step; config default)")
    w.add_argument("--step-height", type=positive_float, default=None, help="swing apex height (m)")
    w.add_argument("--swing-duration", type=positive_float, default=None, help="s (a biped: its single support)")
    w.add_argument("--com-shift-duration", type=positive_float, default=None, help="s (a crawl's)")
    w.add_argument("--com-margin", type=nonnegative_float, default=None,
                   help="CoM distance to the support triangle edges (m; a crawl's)")
    w.add_argument("--yaw-rate", type=finite_float, default=None, help="turning rate (rad/s), 0 = straight")
    w.add_argument("--plot", default=None, help="write the walk figure to this .png")
    w.add_argument("--video", default=None, help="record an .mp4 (a .gif if ffmpeg is missing) or a .gif")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.add_argument("--estimator", choices=["truth", "ekf"], default="truth",
                   help="the state the controller reads: the simulator's (truth) or the EKF's on "
                        "simulated IMU, encoder and torque sensors (docs/estimation.md)")
    w.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the sensor noise (--estimator ekf)")
    w.add_argument("--priorities", action="store_true",
                   help="strict task priorities instead of weights: CoM > swing foot > trunk > posture "
                        "(docs/hierarchy.md)")
    w.add_argument("--floor-friction", type=positive_float, default=None,
                   help="the simulated floor's friction coefficient (the controller keeps the config's)")
    from .soft.options import add_soft_arguments

    add_soft_arguments(w)  # --terrain soft|rigid, --contact-model compliant|rigid, --stiffness ...

    from .trot_cli import add_trot_parser

    add_trot_parser(sub, common, robots, solvers, default_solver)

    from .ros.cli import add_ros_parser

    add_ros_parser(sub, common, robots, positive_float, solvers)

    s = sub.add_parser("stand", parents=[common],
                       help="standing balance in MuJoCo; prints torques and contact forces")
    s.add_argument("--robot", default="hyq", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    s.add_argument("--duration", type=positive_float, default=2.0, help="s (> 0)")
    s.add_argument("--formulation", choices=["reduced", "full"], default="reduced")
    s.add_argument("--solver", choices=solvers, default=default_solver)
    s.add_argument("--com-level", choices=["acceleration", "force"], default="acceleration")

    r = sub.add_parser("reach", parents=[common],
                       help="a hand reaching for a target while the robot balances (MuJoCo)")
    r.add_argument("--robot", default="talos", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    r.add_argument("--hand", default=None, help="hand frame (default: the config's first hand_frames)")
    r.add_argument("--target", type=finite_float, nargs=3, metavar=("DX", "DY", "DZ"), default=None,
                   help="target minus the hand's start, world axes (m; default 0.25 0 0.15)")
    r.add_argument("--duration", type=positive_float, default=2.0, help="s (> 0)")
    m = r.add_mutually_exclusive_group()
    m.add_argument("--priorities", action="store_true",
                   help="strict priorities CoM > trunk > hand > posture (default: weights)")
    m.add_argument("--compare", action="store_true",
                   help="run weights and priorities side by side (the exit code is the priorities run's)")
    r.add_argument("--space", choices=["task", "joint"], default="task",
                   help="an arm (ur5, panda): track the hand (task space) or every joint (joint space)")
    r.add_argument("--solver", choices=solvers, default=default_solver)
    r.add_argument("--plot", default=None, help="write the figure (CoM error, hand error, torques) to this .png")

    c = sub.add_parser("campaign", parents=[common],
                       help="fault campaign: survival boundaries of pushes, payloads, friction ... (TOML spec)")
    c.add_argument("spec", help="campaign spec (.toml, see docs/campaign.md)")
    c.add_argument("--out", default=None, help="output folder (default: campaign_<name>)")
    c.add_argument("--workers", type=positive_int, default=None, help="local worker processes (default: the CPUs)")
    c.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")
    c.add_argument("--serial", action="store_true", help="run every case in this process")
    return p


# ------------------------------------------------------------------------------------------------
# Checks before simulating
# ------------------------------------------------------------------------------------------------


def _describe(e: BaseException) -> str:
    """The exception's message on one line (a KeyError's own, without the quotes str() adds)."""
    text = str(e.args[0]) if isinstance(e, KeyError) and e.args else (str(e) or type(e).__name__)
    return " ".join(text.split())


def _load_robot(name: str):
    import tomllib

    from .robots import load_config

    try:
        return load_config(name)
    except (OSError, ValueError, TypeError, KeyError, tomllib.TOMLDecodeError) as e:
        # TypeError / KeyError: a table with a wrong key, a missing required key
        raise UsageError(f"--robot {name}: {_describe(e)}") from e


def _check_path(path, suffixes, option: str):
    try:
        return check_output_path(path, suffixes, option)
    except (OSError, ValueError) as e:
        raise UsageError(str(e)) from e


def _walk_plan(args):
    """(distance, steps, overrides) of the walk options."""
    distance = args.distance if args.distance is not None or args.steps is not None else 1.0
    overrides = dict(step_length=args.step_length, step_height=args.step_height,
                     swing_duration=args.swing_duration, com_shift_duration=args.com_shift_duration,
                     com_margin=args.com_margin, yaw_rate=args.yaw_rate)
    return distance, args.steps, overrides


def _config_error(config, e: BaseException) -> UsageError:
    return UsageError(f"--robot {config.name}: {_describe(e)}")


def _standing_pose(config, frames=()):
    """(foot positions, CoM) of the config's reference standing pose (Pinocchio): the URDF, SRDF
    and frame names are checked before MuJoCo starts."""
    import numpy as np
    import pinocchio as pin

    from .robots import build_model, reference_configuration

    try:
        model = build_model(config)
        body = () if config.fixed_base else (*config.foot_frames, config.trunk_link)
        missing = [f for f in (*body, *frames) if not model.existFrame(f)]
        if missing:  # before reference_configuration, which would index past the frames
            raise ValueError(f"frames {missing} (foot_frames, trunk_link, hand) are not in {config.urdf}")
        q = reference_configuration(config, model)
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        feet = {f: np.array(data.oMf[model.getFrameId(f)].translation) for f in config.foot_frames}
        return feet, np.array(pin.centerOfMass(model, data, q))
    except (ValueError, KeyError, RuntimeError, OSError) as e:
        # RuntimeError / OSError: Pinocchio refusing the config's URDF / SRDF
        raise _config_error(config, e) from e


def _check_gait(config, distance, steps, overrides) -> float:
    """Plans the walk (a crawl or a biped's) from the reference standing pose, so that an
    infeasible option (a CoM margin the support triangles cannot give, ...) is refused before
    simulating; the simulated start differs from it by the feet's sinking (mm), not enough to
    change feasibility. Returns the planned duration (s)."""
    import math

    from .walk_planning import biped_params, crawl_params, is_biped, make_planner

    feet, com = _standing_pose(config)
    nf = len(config.foot_frames)
    distance = None if steps is not None else distance
    try:
        if is_biped(config):  # resolved: the length is known before planning
            bp = biped_params(config, distance=distance, steps=steps, **overrides).resolved()
            length, what = bp.n_steps * bp.step_duration, f"{bp.n_steps} steps"
        else:
            cycles = None if steps is None else math.ceil(steps / nf)
            cp = crawl_params(config, distance=distance, cycles=cycles, **overrides).resolved(nf)
            length, what = cp.n_cycles * cp.cycle_duration(nf), f"{cp.n_cycles} gait cycles"
        if length > MAX_SIMULATED_SECONDS:
            raise ValueError(f"the walk would last more than {MAX_SIMULATED_SECONDS:g} s simulated "
                             f"({what}): shorten --distance / --steps")
        return make_planner(config, feet, com, distance=distance, steps=steps, **overrides).duration
    except ValueError as e:
        raise UsageError(f"gait of {config.name}: {_describe(e)}") from e


def _check_video_backend(path) -> None:
    """Says up front when an .mp4 will be a .gif (no ffmpeg), instead of surprising at the end."""
    if str(path).lower().endswith(".mp4"):
        try:
            import imageio_ffmpeg

            imageio_ffmpeg.get_ffmpeg_exe()
        except Exception:  # noqa: BLE001 - any failure means no MP4 writer
            print(f"wbid: warning: ffmpeg unavailable, --video {path} will be written as a .gif",
                  file=sys.stderr)


def _prepare(args):
    """Everything that can be checked without simulating; returns the robot config."""
    config = _load_robot(args.robot)
    if args.command in ("stand", "reach"):
        if args.duration > MAX_SIMULATED_SECONDS:
            raise UsageError(f"--duration {args.duration:g}: at most {MAX_SIMULATED_SECONDS:g} s")
        hand = ()
        if args.command == "stand" and config.fixed_base:
            raise UsageError(f"--robot {config.name}: an arm has nothing to balance (wbid reach --robot {config.name})")
        if args.command == "reach":
            if config.fixed_base and (args.compare or args.priorities or args.plot):
                raise UsageError(f"--robot {config.name}: --compare, --priorities and --plot are a "
                                 "balancing robot's (an arm: --space task | joint)")
            if not config.fixed_base and args.space != "task":
                raise UsageError(f"--space joint is an arm's, not {config.name}'s")
            if args.plot is not None:
                _check_path(args.plot, (".png",), "--plot")
            from .reach import Reach

            try:
                hand = (Reach(frame=args.hand).frame_of(config),)
            except ValueError as e:
                raise UsageError(f"--robot {config.name}: {e}") from e
        _standing_pose(config, hand)
    if args.command == "trot":
        from .trot_cli import check_trot

        check_trot(args, config, UsageError, MAX_SIMULATED_SECONDS)
    if args.command == "walk":
        if config.fixed_base:
            raise UsageError(f"--robot {config.name}: an arm does not walk (wbid reach --robot {config.name})")
        if config.has_soles and len(config.foot_frames) != 2:
            raise UsageError(f"--robot {config.name}: a robot on soles walks on two feet, it has "
                             f"{len(config.foot_frames)}")
        if args.plot is not None:
            _check_path(args.plot, (".png",), "--plot")
        if args.video is not None:
            _check_path(args.video, (".mp4", ".gif"), "--video")
            _check_video_backend(args.video)
        from .soft.options import soft_options

        try:
            soft = soft_options(args)
        except ValueError as e:
            raise UsageError(str(e)) from e
        if config.has_soles:  # what is a point-foot quadruped's only
            if args.estimator == "ekf":
                raise UsageError(f"--robot {config.name}: --estimator ekf estimates a point-foot robot "
                                 "(legs of 3 joints); a biped walks on the simulator's state")
            if soft["terrain"] != "rigid" or soft["contact_model"] != "rigid":
                raise UsageError(f"--robot {config.name}: --terrain soft / --contact-model compliant "
                                 "are for point feet (docs/soft_terrain.md)")
        _check_gait(config, *_walk_plan(args))
    return config


# ------------------------------------------------------------------------------------------------
# Commands
# ------------------------------------------------------------------------------------------------


def _floor(args) -> list:
    """The plant's floor friction, when it differs from the config's (a disturbance)."""
    if args.floor_friction is None:
        return []
    from .sim.disturbances import FloorFriction

    return [FloorFriction(args.floor_friction)]


def _walk(args, config) -> int:
    from .soft.options import run_walk_from_args

    distance, steps, overrides = _walk_plan(args)
    result = run_walk_from_args(
        args, config, distance=distance, steps=steps, formulation=args.formulation, solver=args.solver,
        com_level=args.com_level, video=args.video, progress=not args.no_progress,
        step_length=overrides.pop("step_length"), step_height=overrides.pop("step_height"),
        swing_duration=overrides.pop("swing_duration"), gait_overrides=overrides,
        estimator=None if args.estimator == "truth" else args.estimator, seed=args.seed,
        disturbances=_floor(args), **({"priorities": True} if args.priorities else {}),
    )
    print(result.format_summary())  # before the figure: a failed plot must not lose it
    code = EXIT_OK if result.ok else EXIT_FAILED
    if args.plot:
        from .plots import plot_walk

        try:
            plot_walk(result, args.plot)
            print(f"figure: {args.plot}")
        except Exception as e:  # noqa: BLE001 - reported in one line, the run's result is kept
            if getattr(args, "debug", False):
                raise
            print(f"wbid: error: writing the figure {args.plot} failed: {_describe(e)}", file=sys.stderr)
            code = EXIT_FAILED
    if result.video_path is not None:
        print(f"video: {result.video_path}")
    return code


def _stand(args, config) -> int:
    from . import walk

    result = walk.run_stand(config, args.duration, formulation=args.formulation, solver=args.solver,
                            com_level=args.com_level, verbose=True)
    return EXIT_OK if result.ok else EXIT_FAILED


def _reach(args, config) -> int:
    from .reach import DEFAULT_CLI_OFFSET, Reach
    from .stand import run_stand

    if config.fixed_base:
        from .arm import run_arm

        result = run_arm(config, args.duration, args.space, tuple(args.target) if args.target else DEFAULT_CLI_OFFSET,
                         hand=args.hand, solver=args.solver)
        print(result.format_summary())
        return EXIT_OK if result.ok else EXIT_FAILED

    reach = Reach(frame=args.hand, offset=tuple(args.target) if args.target else DEFAULT_CLI_OFFSET)
    modes = (False, True) if args.compare else (args.priorities,)
    results = {}
    for priorities in modes:
        result = run_stand(config, args.duration, solver=args.solver, reach=reach,
                           priorities=priorities, verbose=False)
        print(result.format_summary())
        results["priorities" if priorities else "weights"] = result
    if args.plot:
        from .plots import plot_reach

        plot_reach(results, args.plot)
        print(f"figure: {args.plot}")
    return EXIT_OK if result.ok else EXIT_FAILED


def _trot(args, config) -> int:
    from .trot_cli import trot_command

    return trot_command(args, config)


_COMMANDS = {"walk": _walk, "trot": _trot, "stand": _stand, "reach": _reach}


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the CLI and returns its exit code (see the module docstring)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv  # known before parsing, so a parser crash shows its traceback too
    ros_args = []  # ROS 2's own arguments (remappings, parameters) for the ros nodes
    if "--ros-args" in argv:
        k = argv.index("--ros-args")
        argv, ros_args = argv[:k], argv[k:]
    try:
        args = build_parser().parse_args(argv)
        args.ros_args = ros_args
        debug = args.debug
        if ros_args and args.command != "ros":
            raise UsageError("--ros-args: only the ros nodes take ROS 2 arguments")
        if args.command == "campaign":
            from .campaign.command import campaign_command

            return campaign_command(args, UsageError)
        if args.command == "ros":
            from .ros.cli import ros_command

            return ros_command(args, UsageError)
        config = _prepare(args)
        return _COMMANDS[args.command](args, config)
    except UsageError as e:
        if debug:
            raise
        print(f"wbid: error: {_describe(e)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("wbid: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - one line instead of a traceback, unless --debug
        if debug:
            raise
        print(f"wbid: error: {type(e).__name__}: {_describe(e)} (--debug shows the traceback)",
              file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
