"""A quadruped over ROS 2: the MuJoCo robot and wbid's controller as two nodes talking over DDS
(`wbid ros sim`, `wbid ros controller`), driven by a `geometry_msgs/Twist` as a joystick would.

The robot stands for `--stand` s, then walks while this script publishes a forward Twist, until the
simulator's ground truth has it `--distance` ahead less what it covers after the command stops (a
crawl: half a step, the cycle under way completes; a trot: its braking at 1 m/s²), and stands (a
crawl) or trots in place. Prints both nodes' summaries (JSON, one line each) and the distance.

    .venv/bin/python examples/ros_walk.py                       # HyQ crawls 0.3 m
    .venv/bin/python examples/ros_walk.py --robot go2 --gait trot --distance 3

(`--quick` is the default run. A crawl's speed is clipped to its own, one config step per cycle;
a trot's default is the config's [trot] speed.)
"""

import argparse
import json
import math
import os
import tempfile
import time

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from wbid.robots import load_config
from wbid.ros.inbox import Inbox
from wbid.ros.launch import ros_env, start_node, stop
from wbid.ros.messages import QOS, seconds
from wbid.walk_planning import crawl_params, trot_params


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="hyq")
    parser.add_argument("--gait", default="crawl", choices=("crawl", "trot", "pace", "bound"))
    parser.add_argument("--distance", type=float, default=0.3, help="m to walk (default 0.3)")
    parser.add_argument("--stand", type=float, default=5.0, help="s standing before the Twist (default 5)")
    parser.add_argument("--speed", type=float, default=None,
                        help="commanded m/s (default: a crawl 0.1, clipped; a trot the config's)")
    parser.add_argument("--joint-names", default=None, help="comma-separated effort-controller joint order")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (default: from the pid)")
    parser.add_argument("--quick", action="store_true", help="the default run (for the tests)")
    args = parser.parse_args()

    config = load_config(args.robot)
    if args.gait == "crawl":
        gait = crawl_params(config)
        cycle = gait.cycle_duration(len(config.foot_frames)) + gait.com_shift_duration  # a commanded cycle
        speed = 0.1 if args.speed is None else args.speed
        cycles = max(1, math.ceil(args.distance / gait.step_length - 1e-9))
        duration = args.stand + cycles * cycle + 1.0
        stop_at = args.distance - 0.5 * gait.step_length
    else:  # the commanded trot brakes at 1 m/s² (CommandedTrot's default)
        cruise = trot_params(config, gait=args.gait)[0].speed
        speed = min(cruise if args.speed is None else args.speed, cruise)
        duration = args.stand + args.distance / speed + speed + 2.0
        stop_at = args.distance - 0.5 * speed ** 2
    domain = args.domain if args.domain is not None else 100 + os.getpid() % 100
    env = ros_env(domain)
    names = ["--joint-names", args.joint_names] if args.joint_names else []

    with tempfile.TemporaryDirectory() as tmp:
        out = {k: os.path.join(tmp, f"{k}.json") for k in ("sim", "controller")}
        with open(os.path.join(tmp, "nodes.log"), "w") as log:
            ctrl = start_node("controller", ["--robot", args.robot, "--gait", args.gait, "--summary", out["controller"],
                                             *names], env, log)
            sim = start_node("sim", ["--robot", args.robot, "--duration", f"{duration:.3f}", "--summary", out["sim"],
                                     *names], env, log)
            context = rclpy.Context()
            rclpy.init(context=context, domain_id=domain)
            node = rclpy.create_node("wbid_joystick", context=context)
            pub = node.create_publisher(Twist, "cmd_vel", 10)
            inbox = Inbox(node, {"truth": (Odometry, "ground_truth/odom", QOS), "clock": (Clock, "/clock", QOS)})
            x0, x, t, done = None, 0.0, 0.0, False
            deadline = time.monotonic() + 60 + 20 * duration
            try:
                while sim.poll() is None and time.monotonic() < deadline:
                    inbox.poll(0.05)
                    if inbox.latest["clock"] is not None:
                        t = seconds(inbox.latest["clock"].clock)
                    if inbox.latest["truth"] is not None:
                        px = inbox.latest["truth"].pose.pose.position.x
                        x0 = px if x0 is None else x0
                        x = px - x0
                    done = done or x >= stop_at
                    cmd = Twist()
                    cmd.linear.x = speed if t >= args.stand and not done else 0.0
                    pub.publish(cmd)
            finally:
                node.destroy_node()
                rclpy.shutdown(context=context)
                sim_rc = sim.wait() if sim.poll() is not None else stop(sim)  # (stopped: past the deadline)
                ctrl_rc = stop(ctrl)
        if sim_rc != 0 or ctrl_rc != 0:
            print(open(os.path.join(tmp, "nodes.log")).read())
            raise SystemExit(f"a node failed: sim exit {sim_rc}, controller exit {ctrl_rc}")
        summaries = {k: json.load(open(p)) for k, p in out.items()}
    for k, s in summaries.items():
        print(f"{k}: {json.dumps(s)}")
    s = summaries["sim"]
    print(f"walked {s['displacement_x']:.3f} m in {s['sim_time']:.1f} s (commanded {args.distance} m after "
          f"{args.stand} s standing); fell: {s['fell']}; loop {s['rate_hz']:.0f} Hz, sample → command "
          f"{summaries['controller']['latency_median_us']:.0f} µs median")


if __name__ == "__main__":
    main()
