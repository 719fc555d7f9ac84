"""Command line: ``wbid walk`` (simulated crawl) and ``wbid stand`` (standing balance).

    wbid walk --robot hyq --distance 2 --plot walk.png --video walk.mp4
    wbid walk --robot go2 --distance 0.5 --formulation full --solver proxqp --com-level force
    wbid stand --robot solo12 --duration 2

``python -m wbid walk ...`` is the same. ``walk`` exits with 0 when the robot did not fall and
no QP failed, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from ._wbid import available_solvers, default_solver

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    from .robots import available_configs

    robots = available_configs()
    p = argparse.ArgumentParser(prog="wbid", description="wbid whole-body inverse dynamics demos (MuJoCo)")
    sub = p.add_subparsers(dest="command", required=True)

    w = sub.add_parser("walk", help="static walk (crawl) on flat ground in MuJoCo")
    w.add_argument("--robot", default="hyq", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    g = w.add_mutually_exclusive_group()
    g.add_argument("--distance", type=float, default=None, help="distance to walk (m, default 1)")
    g.add_argument("--steps", type=int, default=None,
                   help="number of foot steps (rounded up to whole gait cycles of 4 steps)")
    w.add_argument("--formulation", choices=["reduced", "full"], default="reduced")
    w.add_argument("--solver", choices=available_solvers(), default=default_solver())
    w.add_argument("--com-level", choices=["acceleration", "force"], default="acceleration",
                   help="CoM task on accelerations (CoMTask) or on contact forces (CoMForceTask)")
    w.add_argument("--step-length", type=float, default=None, help="m per gait cycle (config default)")
    w.add_argument("--step-height", type=float, default=None, help="swing apex height (m)")
    w.add_argument("--swing-duration", type=float, default=None, help="s")
    w.add_argument("--com-shift-duration", type=float, default=None, help="s")
    w.add_argument("--com-margin", type=float, default=None,
                   help="CoM distance to the support triangle edges (m)")
    w.add_argument("--yaw-rate", type=float, default=None, help="turning rate (rad/s), 0 = straight")
    w.add_argument("--plot", default=None, help="write the walk figure to this PNG")
    w.add_argument("--video", default=None, help="record an MP4 (GIF if ffmpeg is missing)")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    from .soft.options import add_soft_arguments

    add_soft_arguments(w)  # --terrain soft|rigid, --contact-model compliant|rigid, --stiffness ...

    s = sub.add_parser("stand", help="standing balance in MuJoCo; prints torques and contact forces")
    s.add_argument("--robot", default="hyq", help=f"bundled config ({', '.join(robots)}) or a TOML path")
    s.add_argument("--duration", type=float, default=2.0, help="s")
    s.add_argument("--formulation", choices=["reduced", "full"], default="reduced")
    s.add_argument("--solver", choices=available_solvers(), default=default_solver())
    s.add_argument("--com-level", choices=["acceleration", "force"], default="acceleration")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(list(sys.argv[1:] if argv is None else argv))
    from . import walk

    if args.command == "walk":
        distance = args.distance if args.distance is not None or args.steps is not None else 1.0
        from .soft.options import run_walk_from_args

        result = run_walk_from_args(
            args,
            args.robot,
            distance=distance,
            steps=args.steps,
            formulation=args.formulation,
            solver=args.solver,
            com_level=args.com_level,
            plot=args.plot,
            video=args.video,
            progress=not args.no_progress,
            step_length=args.step_length,
            step_height=args.step_height,
            swing_duration=args.swing_duration,
            gait_overrides={"com_shift_duration": args.com_shift_duration, "com_margin": args.com_margin,
                            "yaw_rate": args.yaw_rate},
        )
        print(result.format_summary())
        if args.plot:
            print(f"figure: {args.plot}")
        if result.video_path is not None:
            print(f"video: {result.video_path}")
        return 0 if result.ok else 1
    if args.command == "stand":
        result = walk.run_stand(args.robot, args.duration, formulation=args.formulation,
                                solver=args.solver, com_level=args.com_level, verbose=True)
        return 0 if result.summary["qp_failures"] == 0 else 1
    return 2  # pragma: no cover


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
