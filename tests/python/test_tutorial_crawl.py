"""Chapter 9 of the tutorial: examples/tutorial/09_crawl.py --quick (HyQ crawls 0.15 m in MuJoCo,
weighted and with strict priorities), run as a user runs it, in a subprocess. What it prints is
checked against the simulator's logs it writes (--logs: MuJoCo's CoM, foot sites, contacts and
contact forces at every tick), recomputed here with other code (scipy's convex hulls, NumPy
run-length bookkeeping), against closed forms (the force regularisation's CoM sag, the linear
inverted pendulum) and against Pinocchio's model; never against stored numbers."""

import pathlib
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from script_output import parse
from wbid.robots import load_config
from wbid_helpers import pin_model

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNS = ("weighted", "priorities")
G = 9.81
QUICK = 0.15        # m, the --quick walk


@pytest.fixture(scope="module")
def crawl(tmp_path_factory):
    out = tmp_path_factory.mktemp("crawl")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "tutorial" / "09_crawl.py"), "--quick",
         "--plot", str(out / "crawl.png"), "--logs", str(out / "logs.npz")],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with np.load(out / "logs.npz") as logs:
        data = {k: logs[k] for k in logs.files}
    runs = {name: {k[len(name) + 1:]: v for k, v in data.items() if k.startswith(name + "_")} for name in RUNS}
    return parse(proc.stdout), runs, float(data["foot_radius"]), out / "crawl.png"


def hull_margins(points, feet, contact):
    """Per tick, the distance of ``points[k]`` (xy) to the nearest edge of the convex hull of the
    feet in contact (< 0 outside). scipy's hull of each contact set (at its first tick) gives
    the feet's counter-clockwise order; the edges then move with the feet, tick by tick."""
    margins = np.empty(len(points))
    key = contact @ (1 << np.arange(contact.shape[1]))      # the contact set as a number
    starts = np.flatnonzero(np.diff(key, prepend=-1) != 0)
    for a, b in zip(starts, np.append(starts[1:], len(key))):
        on = np.flatnonzero(contact[a])
        hull = ConvexHull(feet[a, on, :2])
        assert len(hull.vertices) == len(on)                # every foot in contact is a corner
        ccw = on[hull.vertices]                              # scipy: counter-clockwise in 2-D
        p0, p1 = feet[a:b, ccw, :2], feet[a:b, np.roll(ccw, -1), :2]
        edge = p1 - p0
        inward = np.stack([-edge[..., 1], edge[..., 0]], axis=-1) / np.linalg.norm(edge, axis=-1)[..., None]
        margins[a:b] = np.einsum("kei,kei->ke", points[a:b, None, :] - p0, inward).min(axis=1)
    return margins


def runs_of(flags):
    """(start, stop) index pairs of the runs of True."""
    d = np.diff(np.concatenate([[0], flags.astype(int), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def test_printed_errors_are_the_simulators(crawl):
    """CoM and swing-foot tracking errors and the feet's slip, as printed, recomputed from the
    simulator's logs."""
    out, runs, radius, _ = crawl
    for name, L in runs.items():
        e = L["com"] - L["com_ref"]
        exy = np.hypot(e[:, 0], e[:, 1])
        for key, value in (("com_err_xy_rms", np.sqrt(np.mean(exy**2))), ("com_err_xy_max", exy.max()),
                           ("com_err_3d_rms", np.sqrt(np.mean(np.sum(e**2, axis=1)))),
                           ("com_err_z_mean", e[:, 2].mean())):
            assert out[f"{name}_{key}"] == pytest.approx(value, rel=1e-9, abs=1e-15), key
        # The swinging foot's site against the swing task's reference (NaN while no task tracks).
        k = np.flatnonzero(L["swing_foot"] >= 0)
        err = np.linalg.norm(L["feet"][k, L["swing_foot"][k]] - L["swing_ref"][k], axis=1)
        assert out[f"{name}_swing_err_max"] == pytest.approx(np.nanmax(err), rel=1e-9)
        # Slip over each stance (planned and in MuJoCo contact): the site's horizontal drift from
        # where the stance began, and the contact point's sliding, ∫ (ṗ_site − ω × r e_z) dt
        # (the rolling of the foot sphere removed; ω of the tick before, as a rectangle rule).
        dt = L["t"][1] - L["t"][0]
        slip = sliding = 0.0
        for j in range(L["feet"].shape[1]):
            p, w = L["feet"][:, j, :2], L["foot_omega"][:, j]
            for a, b in runs_of(L["contact"][:, j] & L["stance"][:, j]):
                slip = max(slip, np.linalg.norm(p[a:b] - p[a], axis=1).max())
                if b - a > 1:
                    rolled = radius * np.column_stack([w[a:b - 1, 1], -w[a:b - 1, 0]]) * dt
                    drift = np.cumsum(np.diff(p[a:b], axis=0) - rolled, axis=0)
                    sliding = max(sliding, np.linalg.norm(drift, axis=1).max())
        assert out[f"{name}_foot_slip_max"] == pytest.approx(slip, rel=1e-9)
        assert out[f"{name}_contact_slip_max"] == pytest.approx(sliding, rel=1e-9)
        # A crawl that walked, tracked and did not slide (bounds, not stored numbers).
        assert out[f"{name}_distance"] > 0.9 * QUICK and out[f"{name}_qp_failures"] == 0
        assert out[f"{name}_com_err_xy_max"] < 1e-3
        assert out[f"{name}_swing_err_max"] < 2e-3
        assert sliding < 2e-3


def test_com_stays_inside_the_support_polygons(crawl):
    """The quasi-static crawl's condition, on the simulator: at every tick at least three feet
    in MuJoCo contact and the CoM inside their convex hull, by nearly the planned margin; the
    CoP of MuJoCo's contact forces inside it too."""
    out, runs, _, _ = crawl
    planned = float(out["com_margin_planned"])
    assert planned == load_config("hyq").gait.com_margin
    for name, L in runs.items():
        S = L
        contact = S["contact"]
        assert contact.sum(axis=1).min() >= 3, f"{name}: fewer than three feet on the ground"
        margins = hull_margins(S["com"][:, :2], S["feet"], contact)
        assert out[f"{name}_com_margin_min"] == pytest.approx(margins.min(), rel=1e-9)
        three = contact.sum(axis=1) == 3
        # On three feet the CoM waits where the planner put it, the margin away from the
        # triangle's nearest edge; it loses no more than a few mm (tracking, the feet rolling).
        assert planned - 5e-3 < margins[three].min() <= planned + 2e-3
        assert margins[~three].min() > margins[three].min()     # four feet: a larger polygon
        fz = S["forces"][:, :, 2]
        cop = (fz[:, :, None] * S["feet"][:, :, :2]).sum(axis=1) / fz.sum(axis=1)[:, None]
        cop_margins = hull_margins(cop, S["feet"], contact)
        assert out[f"{name}_cop_margin_min"] == pytest.approx(cop_margins.min(), rel=1e-9)
        assert cop_margins.min() > 0.5 * planned


def test_cop_is_the_inverted_pendulums(crawl):
    """The CoP leads the CoM by c_z c̈ / g during the CoM shifts (several cm: the CoM alone is
    the CoP only at rest), and equals c − c_z c̈/(g + c̈_z) to within a cm at every tick (Newton
    and Euler with the angular momentum neglected), c̈ by central differences of MuJoCo's CoM."""
    out, runs, _, _ = crawl
    for name, L in runs.items():
        S = L
        t, com = S["t"], S["com"]
        fz = S["forces"][:, :, 2]
        cop = (fz[:, :, None] * S["feet"][:, :, :2]).sum(axis=1) / fz.sum(axis=1)[:, None]
        acc = np.gradient(np.gradient(com, t, axis=0), t, axis=0)
        k = np.arange(2, len(t) - 2)       # central differences of central differences: not the ends
        lip = com[k, :2] - (com[k, 2] / (G + acc[k, 2]))[:, None] * acc[k, :2]
        err = np.linalg.norm(cop[k] - lip, axis=1)
        offset = np.linalg.norm(cop - com[:, :2], axis=1)
        assert out[f"{name}_cop_offset_max"] == pytest.approx(offset.max(), rel=1e-9)
        assert err.max() < 0.02 and out[f"{name}_cop_lip_err_max"] < 0.02
        assert out[f"{name}_cop_lip_err_max"] == pytest.approx(err.max(), abs=2e-3)   # other differences
        assert offset.max() > 0.05      # what the CoM shifts on four feet make of the CoP


def test_weights_against_priorities(crawl):
    """With weights, the force regularisation w ‖f/(m g)‖² pulls the CoM down by w / (n g kp) on
    n feet (it trades the CoM task's vertical acceleration for smaller forces); with priorities
    it sits at the lowest level and the CoM, first, does not sag. One weighted QP per tick
    against three or four levels (four while a foot swings)."""
    out, runs, _, _ = crawl
    w = float(out["force_regularization"])
    assert w == 0.5                 # the default (run_walk's): a sag of 0.1 mm, measurable
    kp = load_config("hyq").controller.kp_com
    n = runs["weighted"]["contact"].sum(axis=1)
    predicted = -np.mean(w / (n * G * kp))
    assert out["com_sag_predicted"] == pytest.approx(predicted, rel=1e-9)
    assert 0.7 * predicted > out["weighted_com_err_z_mean"] > 1.3 * predicted     # both < 0
    assert abs(out["priorities_com_err_z_mean"]) < 0.35 * abs(predicted)
    assert out["priorities_com_err_3d_rms"] < 0.75 * out["weighted_com_err_3d_rms"]
    np.testing.assert_array_equal(out["weighted_levels"], [0])
    np.testing.assert_array_equal(out["priorities_levels"], [3, 4])
    # The tasks do not conflict: the swing foot is tracked as well either way.
    assert out["priorities_swing_err_max"] == pytest.approx(out["weighted_swing_err_max"], rel=0.2)


def test_no_redundancy_in_a_swing(crawl):
    """18 DoF (Pinocchio's model of HyQ) = 9 stance rows + CoM 3 + trunk 3 + swing foot 3."""
    out, _, _, _ = crawl
    assert out["nv"] == pin_model("hyq").nv == 18
    assert out["rows_stance"] == 9 and out["rows_com_trunk_swing"] == 9
    assert out["redundancy_in_swing"] == out["nv"] - 18 == 0


def test_plot_is_written(crawl):
    """--plot wrote a PNG (small: the chapter's figure is committed)."""
    plot = crawl[3]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size < 150_000
