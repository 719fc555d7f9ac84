"""RobotState (the controller's per-tick dynamics) against Pinocchio at random states."""

import numpy as np
import pinocchio as pin

from wbid import problems
from wbid_helpers import pin_model, random_hyq_state


def test_hyq_state_matches_pinocchio():
    robot, ctrl, q0, _ = problems.hyq_standing()
    model = pin_model("hyq")
    data = model.createData()
    rng = np.random.default_rng(7)
    for _ in range(10):
        q, v = random_hyq_state(robot, rng, q0, vel_spread=1.0)
        ctrl.update(q, v)
        st = ctrl.state
        M = pin.crba(model, data, q)
        np.testing.assert_allclose(st.M, np.triu(M) + np.triu(M, 1).T, atol=1e-10)
        np.testing.assert_allclose(st.h, pin.nonLinearEffects(model, data, q, v), atol=1e-10)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for frame in ("lf_foot", "rh_foot", "trunk"):
            fid = model.getFrameId(frame)
            np.testing.assert_allclose(st.frame_position(fid), data.oMf[fid].translation, atol=1e-12)
            np.testing.assert_allclose(st.frame_rotation(fid), data.oMf[fid].rotation, atol=1e-12)
            np.testing.assert_allclose(st.frame_jacobian(fid),
                                       pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED), atol=1e-12)
            np.testing.assert_allclose(st.frame_velocity(fid),
                                       pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector, atol=1e-12)
            # J̇ q̇: the classical acceleration at q̈ = 0
            np.testing.assert_allclose(
                st.frame_drift(fid),
                pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector, atol=1e-10)
        pin.centerOfMass(model, data, q, v, np.zeros(model.nv))
        np.testing.assert_allclose(st.com, data.com[0], atol=1e-12)
        np.testing.assert_allclose(st.com_velocity, data.vcom[0], atol=1e-12)
        np.testing.assert_allclose(st.com_drift, data.acom[0], atol=1e-10)
        np.testing.assert_allclose(st.com_jacobian, pin.jacobianCenterOfMass(model, data, q), atol=1e-12)
