"""The planners driven by a velocity command (a ROS Twist): the commanded crawl (a cycle at a
time) and the commanded trot (the path integrated as time goes), against closed forms."""

import math

import numpy as np
import pytest

from wbid.gait import CommandedCrawl, CrawlParams
from wbid.gait.commanded_trot import CommandedTrot
from wbid.gait.trot import TrotParams


def _square_feet():
    names = ["LH", "LF", "RH", "RF"]
    feet = {"LF": [0.3, 0.2, 0.0], "RF": [0.3, -0.2, 0.0], "LH": [-0.3, 0.2, 0.0], "RH": [-0.3, -0.2, 0.0]}
    return names, {k: np.array(v) for k, v in feet.items()}


def test_commanded_crawl_plans_one_cycle_per_command_and_holds_without():
    names, feet = _square_feet()
    params = CrawlParams(step_length=0.1, com_shift_duration=0.5, swing_duration=0.4)
    crawl = CommandedCrawl(names, feet, [0.0, 0.0, 0.5], params)
    stand_end = crawl.current.duration
    ref = crawl.reference(stand_end + 1.0)  # no command: standing, the CoM still
    assert crawl.n_cycles == 0 and ref.swing_foot is None and np.allclose(ref.com_vel, 0)
    cycle = crawl.segment_duration
    assert crawl.max_speed == pytest.approx(0.1 / cycle)
    assert crawl.command(1.0) == (pytest.approx(crawl.max_speed), 0.0) and crawl.clipped == 1
    t0 = stand_end + 1.0
    crawl.reference(t0)
    assert crawl.n_cycles == 1 and crawl.current.start_time == t0
    assert crawl.current.params.step_length == pytest.approx(0.1)  # the speed's average over the cycle
    # every foot steps once within the cycle, by the step length; then it stands
    crawl.command(0.0)
    end = crawl.reference(t0 + cycle + 1.0)
    assert crawl.n_cycles == 1 and end.swing_foot is None
    for f in names:
        np.testing.assert_allclose(crawl.current.final_footholds[f], feet[f] + [0.1, 0, 0], atol=1e-12)
    assert end.com_pos[0] == pytest.approx(0.1, abs=1e-9)
    # a second cycle, turning: it starts from the first one's footholds and heading
    crawl.command(0.5 * crawl.max_speed, yaw_rate=0.1)
    t1 = t0 + cycle + 2.0
    crawl.reference(t1)
    assert crawl.n_cycles == 2 and crawl.planned_distance == pytest.approx(0.15)
    assert crawl.current.pose(0)[1] == pytest.approx(0.0)
    assert crawl.reference(t1 + cycle).heading == pytest.approx(0.1 * cycle, rel=1e-9)
    with pytest.raises(ValueError):
        crawl.command(math.nan)


def test_commanded_trot_ramps_to_the_command_and_continues_it_in_closed_form():
    names, feet = _square_feet()
    trot = CommandedTrot(names, feet, [0.0, 0.0, 0.5], TrotParams(initial_dwell_duration=0.3), max_speed=1.0,
                         max_acceleration=1.0, max_yaw_acceleration=2.0)
    assert trot.command(2.0, 0.0, 0.5) == (1.0, 0.0, 0.5) and trot.clipped == 1
    trot.reference(0.3)  # the dwell: no motion whatever the command
    assert trot.planned_distance == 0.0
    ref = trot.reference(0.8)  # 0.5 s moving: 0.5 m/s at 1 m/s², 0.5 rad/s reached after 0.25 s
    psi = 0.5 * 2.0 * 0.25 ** 2 + 0.5 * 0.25  # the yaw rate's ramp at 2 rad/s², then 0.5 rad/s
    assert ref.heading == pytest.approx(psi, abs=2e-3) and ref.heading_vel == pytest.approx(0.5)
    np.testing.assert_allclose(ref.com_vel[:2], [math.cos(ref.heading) * 0.5, math.sin(ref.heading) * 0.5], atol=1e-9)
    # ahead: the present motion continued, an exact arc of radius v / ω
    p0, psi0 = ref.com_pos[:2], ref.heading
    for tau in (0.1, 0.3):
        pos, vel, acc, h, rate, _ = trot.base_reference(0.8 + tau)
        centre = p0 + (0.5 / 0.5) * np.array([-math.sin(psi0), math.cos(psi0)])
        np.testing.assert_allclose(np.linalg.norm(pos[:2] - centre), 1.0, atol=1e-12)
        assert h == pytest.approx(psi0 + 0.5 * tau) and rate == 0.5
        np.testing.assert_allclose(acc[:2], 0.5 * np.array([-vel[1], vel[0]]), atol=1e-12)
    trot.command(0.0)
    trot.reference(3.0)
    np.testing.assert_allclose(trot.reference(3.0).com_vel, 0.0, atol=1e-12)
    assert trot.gait_active(100.0) and trot.duration == math.inf
    with pytest.raises(ValueError):
        trot.command(math.inf)


def test_commanded_crawl_keeps_standing_and_says_why_when_a_cycle_cannot_be_planned(monkeypatch):
    """A margin the full support polygon has (0.2 m) but no three-foot triangle (0.14 m): the
    cycle is refused, the robot stands, the reason is kept, and the same command is not retried."""
    import wbid.gait.commanded as commanded

    names, feet = _square_feet()
    crawl = CommandedCrawl(names, feet, [0.0, 0.0, 0.5], CrawlParams(com_margin=0.15))
    crawl.command(0.01)
    t = crawl.current.duration + 0.1
    ref = crawl.reference(t)
    assert crawl.n_cycles == 0 and "step 0" in crawl.last_error and ref.swing_foot is None
    built = []

    def refused(*args, **kwargs):
        built.append(1)
        raise ValueError("x")

    monkeypatch.setattr(commanded, "CrawlPlanner", refused)
    crawl.reference(t + 0.001)
    assert not built  # the same command: not tried again
    crawl.command(0.02)
    crawl.reference(t + 0.002)
    assert built == [1] and crawl.last_error == "x"
