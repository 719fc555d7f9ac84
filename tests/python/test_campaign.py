"""Fault campaigns (wbid.campaign): bisection, spec errors, and a short real campaign run on a
local two-worker Dask cluster and on a process pool, which must give identical results."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from wbid.campaign import CaseOutcome, SpecError, bisect_boundary, parse_spec, run_campaign
from wbid.campaign.bisection import expected_cases


def threshold(seed: int) -> float:
    """Synthetic survival boundary of a seed (N)."""
    return 137.0 + 41.0 * seed


def fake_runner(case) -> CaseOutcome:
    """Survives iff the magnitude is below the seed's threshold (harder up) or above it
    (friction, harder down: survives iff μ > 0.1 × (1 + seed))."""
    if case.kind == "friction":
        ok = case.magnitude > 0.1 * (1 + case.seed)
    else:
        ok = case.magnitude < threshold(case.seed)
    return CaseOutcome(case, ok, {"fell": not ok}, [], [])


@pytest.mark.parametrize("seed", [0, 3, 7])
def test_bisection_converges_to_the_threshold(seed):
    calls = []

    def survives(x):
        calls.append(x)
        return x < threshold(seed)

    r = bisect_boundary(survives, 0.0, 1000.0, 5.0)
    assert r.censored is None
    assert r.boundary < threshold(seed) <= r.failed
    assert r.failed - r.boundary <= 5.0 + 1e-9
    assert r.n_cases == len(calls) == expected_cases(0.0, 1000.0, 5.0) == 2 + 8


def test_bisection_harder_down_and_censored_ends():
    r = bisect_boundary(lambda mu: mu > 0.33, 0.05, 1.0, 0.01, harder="down")
    assert r.boundary > 0.33 >= r.failed and r.boundary - r.failed <= 0.01 + 1e-12
    above = bisect_boundary(lambda x: True, 0.0, 10.0, 1.0)
    assert (above.boundary, above.censored, above.n_cases) == (10.0, "above", 1)
    below = bisect_boundary(lambda x: False, 0.0, 10.0, 1.0)
    assert (below.boundary, below.failed, below.censored, below.n_cases) == (None, 0.0, "below", 2)


def _spec(**scenarios):
    data = {"campaign": {"name": "t", "robot": "hyq", "distance": 0.15, "seeds": 3}, "scenarios": scenarios}
    return parse_spec(data, "t.toml")


def test_campaign_with_an_injected_runner(tmp_path):
    spec = _spec(
        push={"kind": "push", "direction": "left", "time": 0.5, "jitter_time": 0.01, "bisect": {"low": 0, "high": 500, "tolerance": 2},
              "goal": 150},
        friction={"kind": "friction", "magnitudes": [1.0, 0.5, 0.25, 0.15], "goal": 0.25},
    )
    result = run_campaign(spec, tmp_path, serial=True, runner=fake_runner)
    push, friction = result.scenarios
    assert [s.seed for s in push.seeds] == [0, 1, 2]
    for s in push.seeds:
        assert s.boundary < threshold(s.seed) <= s.failed and s.failed - s.boundary <= 2 + 1e-9
    assert push.n_cases == 3 * expected_cases(0, 500, 2)
    assert math.isclose(push.median, push.seeds[1].boundary)
    assert push.goal_met is False  # seed 0's boundary ≈ 137 < 150
    # friction has nothing random: one seed; boundary 0.15 survived (> 0.1)
    assert [s.seed for s in friction.seeds] == [0] and friction.seeds[0].boundary == 0.15
    assert friction.seeds[0].censored == "above" and friction.goal_met is True
    assert result.failed_goals and "push" in result.failed_goals[0]
    table = json.loads((tmp_path / "survival.json").read_text())
    assert table["scenarios"][0]["cases"] == push.n_cases
    assert (tmp_path / "boundaries.png").stat().st_size > 1000
    assert len(list((tmp_path / "failures" / "push").glob("*.json"))) == sum(
        1 for o in push.outcomes if not o.survived)
    assert "| push | push | N | up |" in (tmp_path / "survival.md").read_text()


@pytest.mark.parametrize("scenarios, message", [
    ({"p": {"kind": "push", "direction": "left", "time": 0.5, "magnitudes": [1], "duraton": 0.1}}, "scenarios.p.duraton: unknown key"),
    ({"p": {"kind": "push", "direction": "left", "time": 0.5, "magnitudes": [1], "duration": -1}}, "scenarios.p.duration: must be > 0"),
    ({"p": {"kind": "shove", "magnitudes": [1]}}, "scenarios.p.kind: one of push"),
    ({"p": {"kind": "push", "foot": "lh_foot", "phase": 0.5, "magnitudes": [1], "swing_index": 3}},
     "scenarios.p.swing_index: the walk has 1 swing"),
    ({"p": {"kind": "push", "foot": "xx_foot", "phase": 0.5, "magnitudes": [1]}}, "scenarios.p.foot: 'xx_foot'"),
    ({"p": {"kind": "push", "direction": "left", "time": 99.0, "magnitudes": [1]}}, "scenarios.p.time: 99.0 s"),
    ({"p": {"kind": "friction", "magnitudes": [0.5, -1]}}, "scenarios.p.magnitudes: must be > 0"),
    ({"p": {"kind": "friction", "bisect": {"low": 0.5, "high": 0.1, "tolerance": 0.1}}}, "low must be < high"),
    ({"p": {"kind": "friction", "magnitudes": [1], "bisect": {"low": 0.1, "high": 1, "tolerance": 0.1}}},
     "exactly one of 'magnitudes'"),
    ({"p": {"kind": "latency", "magnitudes": [0.01], "seeds": 0}}, "scenarios.p.seeds: at least 1 seed"),
    ({"p": {"kind": "slope", "direction": "up", "magnitudes": [5]}}, "scenarios.p.direction: one of forward"),
    ({"p": {"kind": "slope", "bisect": {"low": 0, "high": 45, "tolerance": 1}}}, "scenarios.p: a slope must be below 45"),
])
def test_spec_errors_name_the_key(scenarios, message):
    with pytest.raises(SpecError, match=message.replace("(", r"\(").replace(".", r"\.")):
        _spec(**scenarios)


def test_slope_and_mass_error_scenarios_build_their_disturbances():
    import numpy as np

    from wbid.campaign.cases import walk_arguments
    from wbid.campaign.scenarios import SCENARIOS, CaseSetup
    from wbid.campaign.units import make_units
    from wbid.robots import load_config
    from wbid.sim.disturbances import Payload, Slope

    assert (SCENARIOS["slope"].unit, SCENARIOS["slope"].harder) == ("deg", "up")
    config = load_config("hyq")
    setup = SCENARIOS["slope"].build(12.0, {"direction": 90.0}, np.random.default_rng(0), config)
    assert isinstance(setup, CaseSetup) and not setup.run_kwargs
    (slope,) = setup.disturbances
    assert isinstance(slope, Slope) and (slope.angle, slope.direction) == (12.0, 90.0)
    (payload,) = SCENARIOS["mass_error"].build(0.5, {}, np.random.default_rng(0), config).disturbances
    assert isinstance(payload, Payload) and payload.mass == pytest.approx(0.5 * 60.978, rel=1e-4)
    assert tuple(payload.offset) == (0.0, 0.0, 0.0)
    # in a spec: nothing random, one seed; the case carries the direction to the disturbance
    spec = _spec(s={"kind": "slope", "direction": "left", "bisect": {"low": 0, "high": 30, "tolerance": 1}},
                 m={"kind": "mass_error", "magnitudes": [0.5, 1.0]})
    assert [sc.seeds for sc in spec.scenarios] == [(0,), (0,)]
    unit = make_units(spec)[0]
    _, (slope,) = walk_arguments(dataclasses.replace(unit.case, magnitude=8.0), config)
    assert (slope.angle, slope.direction) == (8.0, "left")


def test_ekf_campaign_seeds_choose_the_sensor_noise_draw():
    from wbid.campaign.cases import walk_arguments
    from wbid.campaign.units import make_units
    from wbid.robots import load_config

    config = load_config("hyq")
    scenarios = {"f": {"kind": "friction", "bisect": {"low": 0.1, "high": 0.8, "tolerance": 0.1}},
                 "l": {"kind": "latency", "magnitudes": [0.01, 0.02]},
                 "p": {"kind": "push", "direction": "left", "time": 0.5, "jitter_time": 0.01, "magnitudes": [100]},
                 "n": {"kind": "noise", "magnitudes": [1.0]}}

    def run_seeds(controller):
        data = {"campaign": {"name": "t", "robot": "hyq", "distance": 0.15, "seeds": 3, "controller": controller},
                "scenarios": scenarios}
        spec = parse_spec(data, "t.toml")
        out = {}
        for u in make_units(spec):
            kw, _ = walk_arguments(dataclasses.replace(u.case, magnitude=u.case.magnitude or 0.5), config)
            out.setdefault(u.scenario, []).append((u.seed, kw.get("estimator"), kw.get("seed")))
        return {sc.name: sc.seeds for sc in spec.scenarios}, out

    seeds, kws = run_seeds({"estimator": "ekf"})
    assert seeds == {"f": (0, 1, 2), "l": (0, 1, 2), "p": (0, 1, 2), "n": (0, 1, 2)}  # every seed runs
    for name in "flp":  # the case seed is the sensor-noise seed, in every case of a seed
        assert sorted(set(kws[name])) == [(0, "ekf", 0), (1, "ekf", 1), (2, "ekf", 2)]
    noise = [s for _, _, s in kws["n"]]  # the noise scenario keeps its own draw per seed
    assert len(set(noise)) == 3 and noise != [0, 1, 2]
    # on the true state: unchanged (nothing random runs one seed; no estimator, no seed argument)
    seeds, kws_truth = run_seeds({})
    assert seeds == {"f": (0,), "l": (0,), "p": (0, 1, 2), "n": (0, 1, 2)}
    assert all(k[1:] == (None, None) for name in "flp" for k in kws_truth[name])
    assert [s for _, _, s in kws_truth["n"]] == noise


def test_spec_errors_in_the_campaign_table():
    with pytest.raises(SpecError, match=r"campaign\.survival: 'no_fall' or 'checks'"):
        parse_spec({"campaign": {"survival": "alive"}, "scenarios": {"f": {"kind": "friction", "magnitudes": [1]}}})
    with pytest.raises(SpecError, match=r"campaign\.gait\.swing_time: unknown key"):
        parse_spec({"campaign": {"gait": {"swing_time": 1}}, "scenarios": {"f": {"kind": "friction", "magnitudes": [1]}}})


def test_cli_bad_spec_exit_code(tmp_path, capsys):
    from wbid.cli import main

    spec = tmp_path / "bad.toml"
    spec.write_text('[campaign]\nrobot = "hyq"\n[scenarios.f]\nkind = "friction"\nmagnitudes = ["x"]\n')
    assert main(["campaign", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "scenarios.f.magnitudes: must be a finite number" in err and err.count("\n") == 1


# A real campaign, kept tiny (CI time): one fast crawl cycle (≈ 4.2 s simulated) with a push
# towards the lifted hind foot at mid-swing (HyQ survives 800 N for 0.1 s and falls at 1600 N),
# one scenario, one seed and the fewest cases that give a boundary: 600 N (survived) and
# 1800 N (falls), two units side by side on the two workers, whose results must come back in the
# units' order and make one seed's boundary. Bisection, several seeds and scenarios in the
# reports: test_campaign_with_an_injected_runner.
REAL = {
    "campaign": {"name": "e2e", "robot": "hyq", "distance": 0.15, "seeds": 1,
                 "gait": {"swing_duration": 0.25, "com_shift_duration": 0.25, "unload_duration": 0.05,
                          "load_duration": 0.05}},
    "scenarios": {
        "push": {"kind": "push", "foot": "lh_foot", "phase": 0.5, "direction": "towards_foot",
                 "duration": 0.1, "jitter_time": 0.02, "jitter_angle": 10.0, "magnitudes": [600.0, 1800.0]},
    },
}


def test_real_campaign_dask_and_process_pool_agree(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    spec = parse_spec(REAL, "e2e.toml")
    pool = run_campaign(spec, tmp_path / "pool", workers=2)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        dask = run_campaign(spec, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert pool.table() == dask.table()
    assert [o.to_dict() for r in pool.scenarios for o in r.outcomes] == \
        [o.to_dict() for r in dask.scenarios for o in r.outcomes]
    assert (tmp_path / "pool" / "survival.json").read_text() == (tmp_path / "dask" / "survival.json").read_text()
    (push,) = pool.scenarios
    assert not pool.errors
    assert push.n_cases == 2 and [o.case.magnitude for o in push.outcomes] == [600.0, 1800.0]
    assert [o.survived for o in push.outcomes] == [True, False]
    ((seed, boundary, failed, censored),) = [(s.seed, s.boundary, s.failed, s.censored) for s in push.seeds]
    assert (seed, boundary, failed, censored) == (0, 600.0, 1800.0, None)
    assert json.loads((tmp_path / "dask" / "survival.json").read_text())["scenarios"][0]["cases"] == 2
    for o in push.outcomes:  # the push fired during the first swing of lh_foot, at ≈ mid-swing
        (rec,) = o.records
        assert rec["triggered"] and 0.89 <= rec["start_time"] <= 0.95, rec
        assert rec["force"][1] > 0.9 * o.case.magnitude  # lh_foot is on the left: +y at heading 0
    # the seed's jitter draw: the same at both magnitudes, each case a task of its own (a worker process)
    assert push.outcomes[0].records[0]["start_time"] == push.outcomes[1].records[0]["start_time"]
