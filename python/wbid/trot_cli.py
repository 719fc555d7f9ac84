"""``wbid trot``: a quadruped's dynamic gait in MuJoCo — the convex MPC (:mod:`wbid.trot_mpc`)
above wbid's whole-body controller, or above the plain τ = −Jᵀf mapping (``--mapping jacobian``,
:mod:`wbid.trot_baseline`) for the side by side.

    wbid trot --robot go2 --speed 1.0 --distance 10 --plot trot.png --video trot.mp4
    wbid trot --robot go2 --speed 0.5 --yaw-rate 0.5 --distance 5
    wbid trot --robot hyq --speed 0.5 --distance 2 --mapping jacobian
"""

from __future__ import annotations

__all__ = ["add_trot_parser", "check_trot", "trot_command"]


def add_trot_parser(sub, common, robots, solvers, default_solver) -> None:
    from .validation import finite_float, nonnegative_float, nonnegative_int, positive_float

    t = sub.add_parser("trot", parents=[common],
                       help="a quadruped's trot (pace, bound) under a convex MPC in MuJoCo")
    t.add_argument("--robot", default="go2", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    t.add_argument("--gait", choices=["trot", "pace", "bound"], default="trot")
    t.add_argument("--speed", type=finite_float, default=None, help="forward speed at cruise (m/s; config default)")
    t.add_argument("--lateral-speed", type=finite_float, default=None, help="sideways speed, left > 0 (m/s)")
    t.add_argument("--yaw-rate", type=finite_float, default=None, help="turning rate (rad/s), 0 = straight")
    g = t.add_mutually_exclusive_group()
    g.add_argument("--distance", type=positive_float, default=None, help="path length (m, default 2)")
    g.add_argument("--duration", type=positive_float, default=None,
                   help="time moving instead (s, ramps included; for a turn or trot in place)")
    t.add_argument("--ramp", type=nonnegative_float, default=None, help="speed ramp up and down (s; default 1)")
    t.add_argument("--period", type=positive_float, default=None, help="gait period (s; config default)")
    t.add_argument("--duty", type=positive_float, default=None, help="stance fraction of each foot's cycle, < 1")
    t.add_argument("--step-height", type=positive_float, default=None, help="swing apex height (m)")
    t.add_argument("--mapping", choices=["wbid", "jacobian"], default="wbid",
                   help="below the MPC: wbid's whole-body QP, or tau = -J^T f with a swing PD (the baseline)")
    t.add_argument("--estimator", choices=["truth", "ekf"], default="truth",
                   help="the state the controller and the MPC read: the simulator's (truth) or the EKF's "
                        "on simulated IMU, encoder and torque sensors (docs/estimation.md)")
    t.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the sensor noise (--estimator ekf)")
    t.add_argument("--solver", choices=solvers, default=default_solver)
    t.add_argument("--plot", default=None, help="write the walk figure to this .png")
    t.add_argument("--video", default=None, help="record an .mp4 (a .gif if ffmpeg is missing) or a .gif")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")


def _plan_kwargs(args) -> tuple:
    """(distance, gait overrides) from the options."""
    overrides = dict(speed=args.speed, lateral_speed=args.lateral_speed, yaw_rate=args.yaw_rate,
                     duration=args.duration, ramp_duration=args.ramp, period=args.period, duty=args.duty,
                     step_height=args.step_height)
    distance = args.distance if args.distance is not None else (None if args.duration is not None else 2.0)
    return distance, {k: v for k, v in overrides.items() if v is not None}


def check_trot(args, config, usage_error, max_seconds: float) -> None:
    """Refuses what cannot trot before simulating (``usage_error``: the CLI's exception)."""
    from .walk_planning import check_gait, trot_params

    try:
        check_gait(config, args.gait)
    except ValueError as e:
        raise usage_error(f"--robot {config.name}: {e}") from e

    distance, overrides = _plan_kwargs(args)
    try:
        params, _ = trot_params(config, distance=distance, gait=args.gait, **overrides)
        params.validate()
    except (ValueError, TypeError) as e:
        raise usage_error(str(e)) from e
    speed = max(abs(params.speed), abs(params.lateral_speed))
    moving = params.distance / speed if params.distance is not None and speed > 0 else (params.duration or 0.0)
    if moving + 2 * params.ramp_duration > max_seconds:
        raise usage_error(f"a {moving:.0f} s {args.gait}: at most {max_seconds:g} s")
    from .cli import _check_path, _check_video_backend

    for path, suffixes, option in ((args.plot, (".png",), "--plot"), (args.video, (".mp4", ".gif"), "--video")):
        if path is not None:
            _check_path(path, suffixes, option)
    if args.video is not None:
        _check_video_backend(args.video)


def trot_command(args, config) -> int:
    from .walk import run_walk

    factory = None
    distance, overrides = _plan_kwargs(args)
    if args.mapping == "jacobian":
        from .trot_baseline import BASELINE_OVERRIDES, ForceMappingController

        factory = ForceMappingController
        overrides = {**BASELINE_OVERRIDES, **overrides}
    result = run_walk(config, distance=distance, gait=args.gait, gait_overrides=overrides, solver=args.solver,
                      video=args.video, progress=not args.no_progress, controller_factory=factory,
                      estimator=None if args.estimator == "truth" else args.estimator, seed=args.seed)
    print(result.format_summary())
    code = 0 if result.ok else 1
    if args.plot:
        from .plots import plot_walk

        plot_walk(result, args.plot)
        print(f"figure: {args.plot}")
    if result.video_path is not None:
        print(f"video: {result.video_path}")
    return code
