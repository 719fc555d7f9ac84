"""A dynamic gait (issue 13): the trot's plan against closed forms (wbid.gait.TrotPlanner), a 2 m
trot of Go2 at 1 m/s in MuJoCo under the convex MPC and wbid (acceptance bounds), the same MPC
above τ = −Jᵀf (the baseline: its feet slide, its base pitches), and the CLI's refusals."""

import math

import numpy as np
import pytest

from wbid.gait import GAITS, raibert_foothold, swing_trajectory
from wbid.gait.trot import TrotParams, TrotPlanner

FEET = {"FL": np.array([0.19, 0.14, 0.02]), "FR": np.array([0.19, -0.14, 0.02]),
        "HL": np.array([-0.19, 0.14, 0.02]), "HR": np.array([-0.19, -0.14, 0.02])}
COM = np.array([0.0, 0.0, 0.3])


def planner(**kw):
    params = TrotParams(**{"period": 0.3, **kw})
    return TrotPlanner(list(FEET), FEET, COM, params)


def test_the_path_is_the_command_integrated():
    pl = planner(speed=1.0, distance=3.0, ramp_duration=0.5)
    assert pl.planned_distance == pytest.approx(3.0, rel=1e-4)
    pos, vel, acc, psi, rate, _ = pl.base_reference(pl.t_go + 0.5 + 0.1)  # at cruise
    assert vel[:2] == pytest.approx([1.0, 0.0]) and np.allclose(acc, 0) and psi == 0 and rate == 0
    assert pl.base_reference(pl.duration)[1] == pytest.approx(np.zeros(3))  # at rest at the end
    # the velocity is the derivative of the position, the acceleration of the velocity
    t, h = pl.t_go + 0.2, 1e-4
    (p0, v0, a0, *_), (p1, v1, *_) = pl.base_reference(t), pl.base_reference(t + h)
    assert (p1 - p0) / h == pytest.approx(v0 + 0.5 * h * a0, abs=2e-3)
    assert (v1 - v0) / h == pytest.approx(a0, abs=5e-2)
    # turning: the heading advances by the rate over cruise plus one ramp (two half ramps)
    pl = planner(speed=0.5, yaw_rate=0.5, distance=None, duration=4.0, ramp_duration=1.0)
    assert pl.base_reference(pl.duration)[3] == pytest.approx(0.5 * (pl.cruise + pl.ramp), rel=1e-4)


def test_the_schedule_starts_and_ends_on_all_feet():
    pl = planner(speed=0.5, distance=1.0)
    assert all(pl.in_stance(f, pl.t_go - 1e-3) for f in FEET)
    assert all(pl.in_stance(f, pl.t_stop) for f in FEET)
    assert (pl.t_stop - pl.t_go) / (0.5 * 0.3) == pytest.approx(round((pl.t_stop - pl.t_go) / 0.15))
    t = pl.t_go + 0.01  # one diagonal pair swings (trot offsets), the other stands
    swinging = {f for f in FEET if not pl.in_stance(f, t)}
    assert swinging in ({"FL", "HR"}, {"FR", "HL"})
    table = pl.contact_table(t, 0.03, 10)
    assert table.shape == (10, 4) and table[0].sum() == 2
    assert table.tolist() == [[pl.in_stance(f, t + 0.03 * k) for f in pl.feet] for k in range(10)]


def test_swing_feet_go_from_lift_off_to_the_raibert_foothold():
    pl = planner(speed=1.0, distance=2.0, ramp_duration=0.2, foothold_freeze=1.0)
    g = pl.gait
    t = pl.t_go + 0.6 + 0.2 * g.swing_duration  # at cruise, 20 % into a swing
    foot = next(f for f in FEET if not pl.in_stance(f, t))
    t_lift = pl.swing_start(foot, t)
    lift = FEET[foot] + np.array([0.3, 0.0, 0.0])
    com, vel = np.array([0.7, 0.01, 0.3]), np.array([1.05, 0.02, 0.0])
    pl.observe(t_lift - 1e-3, COM, vel, 0.0, {f: lift if f == foot else FEET[f] for f in FEET})  # last in stance
    pl.observe(t, com, vel, 0.0, {f: FEET[f] for f in FEET})
    t_td = pl.schedule.time_to_touchdown(foot, t)
    hip = com[:2] + pl.hip_offsets[foot] + np.array([1.0, 0.0]) * t_td
    expected = raibert_foothold(hip, vel, [1.0, 0.0], g.stance_duration, 0.28, ground_height=0.02,
                                max_offset=pl.params.max_foot_offset)
    assert pl.foothold(foot) == pytest.approx(expected, abs=1e-9)
    p, v, a = pl.reference(t).swings[foot]
    ps, vs, as_ = swing_trajectory(pl._lift[foot][1], expected, pl.params.step_height, g.swing_duration, t - t_lift)
    assert p == pytest.approx(ps) and v == pytest.approx(vs) and a == pytest.approx(as_)
    assert pl._lift[foot][1] == pytest.approx(lift)  # where the foot stood last
    # an early touchdown keeps the foot in stance until its next lift-off
    t_early = t - 0.2 * g.swing_duration + 0.8 * g.swing_duration
    assert foot in pl.touchdown_candidates(t_early)
    assert pl.touchdown(foot, t_early, expected)
    assert pl.in_stance(foot, t_early + 0.5 * (t_td - 0.6 * g.swing_duration))
    assert not pl.touchdown(foot, t_early + 1e-3, expected)  # already down


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="duty"):
        planner(duty=1.0)
    with pytest.raises(ValueError, match="unknown gait"):
        planner(gait="gallop")
    with pytest.raises(ValueError):
        planner(speed=float("nan"))
    assert GAITS["trot"].period == 0.5  # the planner's period override did not touch the shared gait


@pytest.fixture(scope="module")
def trots():
    pytest.importorskip("mujoco")
    from wbid.trot_baseline import BASELINE_OVERRIDES, ForceMappingController
    from wbid.walk import run_walk

    kw = dict(distance=2.0, gait="trot", progress=False)
    return (run_walk("go2", gait_overrides={"speed": 1.0}, **kw),
            run_walk("go2", controller_factory=ForceMappingController,
                     gait_overrides={"speed": 1.0, **BASELINE_OVERRIDES}, **kw))


def test_go2_trots_at_one_metre_per_second_under_the_mpc(trots):
    s = trots[0].summary
    assert not s["fell"] and s["qp_failures"] == 0 and s["mpc_failures"] == 0
    assert s["distance_fraction"] > 0.97
    assert s["velocity_err_fraction"] < 0.03  # the stride-averaged velocity against the 1 m/s command
    assert s["com_err_xy_rms"] < 0.02 and s["contact_slip_max"] < 0.005  # the CoM lags the path by ≈ 1 cm
    assert max(s["base_roll_ptp"], s["base_pitch_ptp"]) < 0.02
    assert s["mpc_solves"] > 300 and trots[0].ok
    logs = trots[0].logs
    two = (~logs["stance"]).sum(axis=1) == 2  # a diagonal pair in the air at once, as planned
    assert two.mean() > 0.5


def test_the_same_mpc_above_jacobian_transposes_tracks_worse(trots):
    """τ = −Jᵀf trots too, its CoM as near the path, but its stance feet slide (no friction cone
    below the MPC's pyramids once the legs' own dynamics add to the forces) and its base pitches."""
    wbid_run, baseline = (t.summary for t in trots)
    assert not baseline["fell"]
    assert baseline["contact_slip_max"] > 10 * wbid_run["contact_slip_max"]
    assert baseline["base_pitch_ptp"] > 10 * wbid_run["base_pitch_ptp"]
    assert baseline["velocity_err_instant_rms"] > 1.5 * wbid_run["velocity_err_instant_rms"]


def test_the_cli_refuses_what_cannot_trot(capsys):
    from wbid.cli import main

    assert main(["trot", "--robot", "talos"]) == 2
    assert "four point feet" in capsys.readouterr().err
    assert main(["trot", "--duty", "1"]) == 2
    assert main(["trot", "--distance", "1e6"]) == 2
    assert "at most" in capsys.readouterr().err


def test_an_unknown_trot_key_in_a_config_is_refused(tmp_path):
    from wbid.robots import CONFIG_DIR, load_config

    text = (CONFIG_DIR / "go2.toml").read_text().replace("[trot]\n", "[trot]\ngallop = 1\n")
    path = tmp_path / "go2x.toml"
    path.write_text(text.replace('urdf = "', f'robots_dir = "{load_config("go2").robots_dir}"\nurdf = "'))
    with pytest.raises(ValueError, match="gallop"):
        load_config(path)
    assert math.isclose(load_config("go2").trot_gains.w_force, 1.0)


def test_a_late_foot_keeps_swinging_down_until_it_touches():
    pl = planner(speed=0.5, distance=2.0, max_late=0.05, late_descent_speed=0.3)
    t = pl.t_go + 0.5 * pl.gait.swing_duration
    foot = next(f for f in FEET if not pl.in_stance(f, t))
    t_td = t + pl.schedule.time_to_touchdown(foot, t)  # its planned touchdown
    down = {f: True for f in FEET}
    for tt in np.arange(t, t_td, 1e-3):
        pl.observe(tt, COM, np.zeros(3), 0.0, FEET, down)
    target = pl.foothold(foot)
    up = dict(down, **{foot: False})
    near = dict(FEET, **{foot: FEET[foot] + [0, 0, 0.005]})
    pl.observe(t_td + 0.001, COM, np.zeros(3), 0.0, near, up)  # 5 mm short of the ground: stance
    assert pl.in_stance(foot, t_td + 0.001)
    pl._down[foot] = None  # (as if that stance had not been seen)
    high = dict(FEET, **{foot: FEET[foot] + [0, 0, 0.03]})
    pl.observe(t_td + 0.01, COM, np.zeros(3), 0.0, high, up)  # its stance began, 3 cm up, no contact
    assert not pl.in_stance(foot, t_td + 0.01) and pl.late_touchdowns == 1
    assert not pl.contact_table(t_td + 0.01, 0.03, 3)[0, pl.feet.index(foot)]  # no MPC force on it
    p, v, _ = pl.reference(t_td + 0.02).swings[foot]
    assert p == pytest.approx(target - [0, 0, 0.3 * 0.02]) and v == pytest.approx([0, 0, -0.3])
    assert foot in pl.touchdown_candidates(t_td + 0.02)
    assert pl.touchdown_offset(foot, t_td + 0.02) == pytest.approx(0.02)
    assert pl.touchdown(foot, t_td + 0.02, p) and pl.in_stance(foot, t_td + 0.021)
    # another late stance, never touching: stance anyway after max_late
    t2 = t_td + pl.gait.period
    pl.observe(t2 + 0.001, COM, np.zeros(3), 0.0, high, up)
    assert not pl.in_stance(foot, t2 + 0.001)
    pl.observe(t2 + 0.06, COM, np.zeros(3), 0.0, high, up)
    assert pl.in_stance(foot, t2 + 0.06)


def test_go2_trotting_survives_a_lateral_push_of_30_percent_of_its_weight():
    pytest.importorskip("mujoco")
    from wbid.sim.disturbances import Push
    from wbid.walk import run_walk

    weight = 16.085 * 9.81  # Go2 (RobotModel.mass)
    push = Push(0.3 * weight, "left", 0.1, time=1.8)  # at cruise
    r = run_walk("go2", distance=2.0, gait="trot", gait_overrides={"speed": 1.0}, progress=False, disturbances=[push])
    rec, s = push.record(), r.summary
    assert rec["triggered"] and rec["start_time"] == pytest.approx(1.8)
    assert not s["fell"] and s["qp_failures"] == 0 and s["mpc_failures"] == 0
    assert s["velocity_err_max"] > 0.05  # the push was felt: the stride-averaged velocity left the command
    assert s["contact_slip_max"] < 0.02 and s["distance_fraction"] > 0.95


def test_go2_trots_on_the_estimators_state():
    """The controller, the footholds and the MPC on the EKF's state (simulated IMU, encoders,
    torques with their data-sheet noise), not MuJoCo's: the trot holds, the estimate stays near
    the truth."""
    pytest.importorskip("mujoco")
    from wbid.walk import run_walk

    s = run_walk("go2", distance=2.0, gait="trot", gait_overrides={"speed": 1.0}, estimator="ekf",
                 progress=False).summary
    assert not s["fell"] and s["qp_failures"] == 0 and s["mpc_failures"] == 0
    assert s["estimate_error_xy"] < 0.05 and s["velocity_err_fraction"] < 0.05
    assert s["contact_slip_max"] < 0.01
