"""FrameTask rows against finite differences of the frame's placement (fd_helpers: steps and
tolerances). The header's rows: J q̈ = ẍ_des + Kp e + Kd (ẋ_des − ẋ) − J̇ q̇, [linear; angular]
at the frame origin, with e = [p_des − p; log(R_des Rᵀ)], all in World axes or, for Local, the
same vectors re-expressed in the frame's axes (each 3-block times Rᵀ); Position keeps rows 0-2,
Orientation rows 3-5."""

import numpy as np
import pinocchio as pin
import pytest

import wbid
import fd_helpers as fd

TYPES = {"pose": (wbid.FrameTaskType.Pose, slice(0, 6)),
         "position": (wbid.FrameTaskType.Position, slice(0, 3)),
         "orientation": (wbid.FrameTaskType.Orientation, slice(3, 6))}
AXES = {"world": wbid.Axes.World, "local": wbid.Axes.Local}


def _in_task_axes(axes, R, x):
    return fd.block_rotate(R, x) if axes == "local" else np.asarray(x)


@pytest.mark.parametrize("axes", AXES)
@pytest.mark.parametrize("kind", TYPES)
@pytest.mark.parametrize("name", fd.ROBOTS)
def test_jacobian_and_drift(name, kind, axes):
    """Zero gains and references: A = J and b = −J̇ q̇, against the FD of [p; log3(R R₀ᵀ)]."""
    r = fd.load(name)
    fid = r.frame(fd.ROBOTS[name])
    ftype, sel = TYPES[kind]
    task = wbid.FrameTask(r.robot, fd.ROBOTS[name], type=ftype, axes=AXES[axes])
    ctrl = r.controller(task)
    for q, v in fd.random_states(r, seed=1):
        p, R = fd.placement(r, fid, q)
        task.set_reference(p, R)
        rows = fd.rows_at(ctrl, task, q, v)
        f = fd.frame_chart(r, fid, q)
        J = _in_task_axes(axes, R, fd.jacobian_fd(f, r, q))[sel]
        drift = _in_task_axes(axes, R, fd.drift_fd(f, r, q, v))[sel]
        assert rows.rows == J.shape[0]
        fd.check(rows.A_qdd, J, fd.JAC_RTOL, f"{name} {kind} {axes} J")
        fd.check(rows.b, -drift, fd.DRIFT_RTOL, f"{name} {kind} {axes} drift")
        np.testing.assert_array_equal(rows.upper, rows.lower)


@pytest.mark.parametrize("axes", AXES)
@pytest.mark.parametrize("name", fd.ROBOTS)
def test_gains_and_references_enter_b(name, axes):
    """Per-axis kp, kd (distinct values: a permuted axis is caught), a reference pose off the
    current one, a reference velocity and acceleration in the task's axes."""
    r = fd.load(name)
    fid = r.frame(fd.ROBOTS[name])
    kp, kd = np.arange(10.0, 70.0, 10.0), np.arange(1.0, 7.0)
    task = wbid.FrameTask(r.robot, fd.ROBOTS[name], axes=AXES[axes], kp=kp, kd=kd)
    ctrl = r.controller(task)
    rng = np.random.default_rng(2)
    for q, v in fd.random_states(r, seed=2):
        p, R = fd.placement(r, fid, q)
        p_des, R_des = p + rng.uniform(-0.1, 0.1, 3), fd.random_rotation(rng, 0.3) @ R
        v_des, a_des = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
        task.set_reference(p_des, R_des, v_des, a_des)
        rows = fd.rows_at(ctrl, task, q, v)
        f = fd.frame_chart(r, fid, q)
        e = _in_task_axes(axes, R, np.concatenate([p_des - p, pin.log3(R_des @ R.T)]))
        xdot = _in_task_axes(axes, R, fd.rate_fd(f, r, q, v))
        drift = _in_task_axes(axes, R, fd.drift_fd(f, r, q, v))
        b = a_des + kp * e + kd * (v_des - xdot) - drift
        fd.check(rows.b, b, fd.DRIFT_RTOL, f"{name} {axes} b")
        fd.assert_terms_matter(b, fd.DRIFT_RTOL, a_des=a_des, kp_e=kp * e, kd_edot=kd * (v_des - xdot),
                               drift=drift)
        np.testing.assert_allclose(task.error, e, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["panda", "talos"])
def test_mask_zeroes_its_rows_only(name):
    r = fd.load(name)
    mask = np.array([1.0, 0.0, 1.0, 0.0, 1.0, 1.0])
    kw = dict(axes=wbid.Axes.Local, kp=30.0, kd=5.0)
    full = wbid.FrameTask(r.robot, fd.ROBOTS[name], name="full", **kw)
    masked = wbid.FrameTask(r.robot, fd.ROBOTS[name], name="masked", **kw)
    masked.mask = mask
    ctrl = r.controller(full, masked)
    fid = r.frame(fd.ROBOTS[name])
    q, v = fd.random_states(r, seed=3, n=1)[0]
    p, R = fd.placement(r, fid, q)
    for task in (full, masked):
        task.set_reference(p + 0.05, R)
    ctrl.update(q, v)
    a, b = full.compute_rows(ctrl), masked.compute_rows(ctrl)
    keep = mask == 1
    np.testing.assert_array_equal(b.A_qdd[keep], a.A_qdd[keep])
    np.testing.assert_array_equal(b.b[keep], a.b[keep])
    assert not b.A_qdd[~keep].any() and not b.b[~keep].any() and not b.upper[~keep].any()
    assert np.abs(a.A_qdd[~keep]).max() > 0.1 and np.abs(a.b[~keep]).max() > 0.1
