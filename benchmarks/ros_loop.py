"""The control loop over DDS (`wbid ros sim` + `wbid ros controller`, HyQ standing, lock-step):
the rate the loop achieves, the sensor-to-command latency the simulator sees (a sample published →
the command computed from it received by the middleware: two DDS hops and the controller), the
controller's own latency (the sample received by its middleware → the command published) and QP
step. Side by side in one run: the lock-step loop (as fast as both nodes go) with the command before
the estimator's update (the default) and after it (`--estimate-first`), and the sim stepping on the
wall clock at 1 kHz (`--mode realtime`, the controller idle when a sample comes, as on a robot).
Wall time: the machine's load is printed; results appended to benchmarks/ros_loop.json.

    .venv/bin/python benchmarks/ros_loop.py [--duration 10] [--robot hyq]
"""

import argparse
import json
import os
import pathlib
import tempfile
import time

from wbid.ros.launch import ros_env, start_node, stop


def run(robot: str, duration: float, extra: list, domain: int, sim_extra=()) -> dict:
    env = ros_env(domain)
    with tempfile.TemporaryDirectory() as tmp:
        ctrl_json, sim_json = os.path.join(tmp, "c.json"), os.path.join(tmp, "s.json")
        with open(os.path.join(tmp, "log"), "w") as log:
            ctrl = start_node("controller", ["--robot", robot, "--summary", ctrl_json, *extra], env, log)
            sim = start_node("sim", ["--robot", robot, "--duration", str(duration), "--summary", sim_json,
                                      *sim_extra], env, log)
            sim.wait(600)
            stop(ctrl)
        s, c = json.load(open(sim_json)), json.load(open(ctrl_json))
    assert not s["fell"], s
    return {"rate_hz": s["rate_hz"], "round_trip_median_us": s["round_trip_median_us"],
            "round_trip_p99_us": s["round_trip_p99_us"], "sample_to_command_median_us": c["latency_median_us"],
            "sample_to_command_p99_us": c["latency_p99_us"], "compute_median_us": c["compute_median_us"],
            "compute_p99_us": c["compute_p99_us"], "command_hop_median_us": s["command_hop_median_us"],
            "command_hop_p99_us": s["command_hop_p99_us"], "step_time_median_us": c["step_time_median_us"],
            "step_time_p99_us": c["step_time_p99_us"], "damping_steps": s["damping_steps"],
            "stale_events": c["stale_events"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="hyq")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated s per run")
    args = parser.parse_args()
    load0 = os.getloadavg()
    rows = {}
    cases = (("sync, command first (default)", [], []), ("sync, estimate first", ["--estimate-first"], []),
             ("realtime 1 kHz, command first", [], ["--mode", "realtime"]))
    for i, (name, extra, sim_extra) in enumerate(cases):
        rows[name] = run(args.robot, args.duration, extra, 150 + i, sim_extra)
    load1 = os.getloadavg()
    print(f"{args.robot} standing {args.duration:g} s over DDS (rmw_fastrtps_cpp); "
          f"load {load0[0]:.2f} before, {load1[0]:.2f} after; {os.cpu_count()} CPUs")
    print("µs, median / p99. round trip: a sample published → its command received (sync only: the answer is\n"
          "unambiguous); sample → command: the sample published → the command published (the controller's\n"
          "clock); compute: the sample received → the command published; hop: a command published → received.")
    print(f"{'loop, controller order':<32}{'rate Hz':>8}{'round trip':>14}{'sample→command':>16}{'compute':>13}"
          f"{'hop':>11}{'QP step':>13}")
    for name, r in rows.items():
        def pair(k):
            return f"{r[k + '_median_us']:6.0f} /{r[k + '_p99_us']:5.0f}"
        print(f"{name:<32}{r['rate_hz']:8.0f}{pair('round_trip'):>14}{pair('sample_to_command'):>16}"
              f"{pair('compute'):>13}{pair('command_hop'):>11}{pair('step_time'):>13}")
    out = pathlib.Path(__file__).with_name("ros_loop.json")
    history = json.loads(out.read_text()) if out.exists() else []
    history.append({"date": time.strftime("%Y-%m-%d %H:%M"), "robot": args.robot, "duration": args.duration,
                    "load": [load0[0], load1[0]], "runs": rows})
    out.write_text(json.dumps(history, indent=1) + "\n")


if __name__ == "__main__":
    main()
