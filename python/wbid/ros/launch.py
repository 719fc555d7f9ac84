"""Starting the nodes as processes (no ``ros2 launch`` on PyPI): what the tests, the benchmark and
a script that runs the whole loop on one machine use.

    env = ros_env(domain_id=7)
    sim = start_node("sim", ["--robot", "hyq", "--duration", "10"], env)
    ctrl = start_node("controller", ["--robot", "hyq"], env)
    sim.wait(); stop(ctrl)
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from typing import Optional, Sequence

__all__ = ["ros_env", "start_node", "stop"]


def ros_env(domain_id: int, base: Optional[dict] = None) -> dict:
    """The environment of a node: its DDS domain, discovery on this machine only (two runs on
    different domains never see each other's topics)."""
    env = dict(os.environ if base is None else base)
    env.update(ROS_DOMAIN_ID=str(int(domain_id)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return env


def start_node(node: str, args: Sequence[str], env: dict, log=None) -> subprocess.Popen:
    """``wbid ros <node> <args>`` with this Python, its output to ``log`` (a file object; default
    inherited)."""
    return subprocess.Popen([sys.executable, "-m", "wbid", "ros", node, *args], env=env, stdout=log,
                            stderr=subprocess.STDOUT if log is not None else None)


def stop(process: subprocess.Popen, timeout: float = 20.0) -> int:
    """SIGINT (the nodes' clean shutdown: a last safe command, the summary), then its exit code;
    killed if it has not exited within ``timeout`` s."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        return process.wait(timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        raise
