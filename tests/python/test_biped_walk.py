"""Biped walks of Talos and G1 in MuJoCo (wbid.walk.run_walk with wbid.gait.BipedPlanner), judged
on the simulator: no fall, no QP failure, the soles landing where planned and not slipping, the
CoM and its divergent component following the plan, the pelvis upright, a turn's heading."""

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("wbid._wbid")

from wbid.cli import main  # noqa: E402
from wbid.sim import MujocoSim  # noqa: E402
from wbid.sim.conversions import quat_xyzw_to_matrix  # noqa: E402
from wbid.walk import run_walk  # noqa: E402
from wbid.walk_planning import make_planner  # noqa: E402


def walk(robot, **kw):
    sim = MujocoSim(robot)
    result = run_walk(robot, progress=False, sim=sim, **kw)
    print("\n" + result.format_summary())
    return result, sim


def check_walk(result, sim, com_err_max, turn=0.0):
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    assert s["qp_failures"] == 0
    assert result.ok, result.failed_checks
    assert s["contact_slip_max"] < 0.01  # the sole slip bound
    assert s["com_err_xy_max"] < com_err_max
    assert 0.0 < s["dcm_err_xy_rms"] <= s["dcm_err_xy_max"] < 4 * com_err_max
    assert s["swing_err_max"] < 0.005
    assert s["base_roll_ptp"] < 0.02 and s["base_pitch_ptp"] < 0.02
    # the soles stand where the plan put them (MuJoCo's sites against the planner's footholds,
    # planned again from the logged start; the CoM height offset does not move the footholds)
    L = result.logs
    start = {f: L["feet"][0, j] for j, f in enumerate(result.feet_names)}
    planned = make_planner(sim.config, start, L["com_ref"][0], steps=result.params.n_steps,
                           yaw_rate=result.params.yaw_rate).final_footholds
    end = sim.foot_positions()
    for f in result.feet_names:
        assert np.linalg.norm(end[f][:2] - planned[f][:2]) < 0.01, f
    q, _ = sim.state()
    R = quat_xyzw_to_matrix(q[3:7])
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(turn, abs=0.03)


def test_talos_walks_turning():
    yaw_rate = 0.2
    result, sim = walk("talos", steps=5, gait_overrides={"yaw_rate": yaw_rate})
    p = result.params
    assert p.n_steps == 5 and p.step_length == pytest.approx(0.25)
    check_walk(result, sim, com_err_max=0.003, turn=yaw_rate * p.step_duration * (p.n_steps - 1))
    assert result.summary["distance_fraction"] > 0.9


def test_g1_walks():
    result, sim = walk("g1", distance=0.66)
    s = result.summary
    assert result.params.n_steps == 4
    check_walk(result, sim, com_err_max=0.012)
    # 0.37 m/s between the dwells: 0.22 m per 0.6 s step
    assert s["distance"] == pytest.approx(0.66, abs=0.03)


def test_cli_walks_a_humanoid(capsys):
    assert main(["walk", "--robot", "talos", "--steps", "2", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "talos walk" in out and "dcm_err_xy_rms" in out and "verdict: ok" in out


def test_cli_refuses_a_crawl_option_for_a_biped(capsys):
    assert main(["walk", "--robot", "g1", "--com-margin", "0.02"]) == 2
    assert "a crawl's parameter" in capsys.readouterr().err


def test_talos_steps_to_catch_a_push_it_falls_under_without():
    """Standing Talos pushed backwards on the trunk, 400 N for 0.1 s: without a step it falls;
    with the push recovery it steps once (the capture point left the soles) and stands."""
    from wbid.sim.disturbances import Push

    def run(recovery):
        return run_walk("talos", distance=0.0, progress=False, push_recovery=recovery,
                        gait_overrides={"final_dwell_duration": 3.0},
                        disturbances=[Push(400.0, direction="backward", duration=0.1, time=1.0)])

    assert run(False).summary["fell"]
    result = run(True)
    s = result.summary
    print("\n" + result.format_summary())
    assert not s["fell"], s["fall_reason"]
    assert s["push_steps"] == 1 and s["qp_failures"] == 0
    assert 1.0 < s["push_reaction_times"][0] < 1.5  # once ξ left the soles (1.33 s measured)
    assert 0.05 < s["push_step_shift_max"] <= 0.4
