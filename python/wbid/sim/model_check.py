"""Check at start that the simulator's robot has the controller's masses and inertias.

Pinocchio and MuJoCo load the same cleaned URDF text, but each library has its own rules
(MuJoCo's ``inertiafromgeom``, ``balanceinertia``, ``fusestatic``, minimum masses; Pinocchio's
lumping of fixed links): a difference would make the simulation validate a robot the controller
does not model. The comparison is per moving body: Pinocchio joint ``j`` (``model.inertias[j]``,
every link welded to it by fixed joints lumped in) against the MuJoCo body carrying the joint of
the same name plus its static descendants (those MuJoCo's ``fusestatic`` did not fuse), so
fused and unfused static bodies compare alike. Mass, centre of mass and rotational inertia
about the centre of mass, all in the joint (body) frame, and the total mass.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["MASS_RTOL", "body_inertias_mujoco", "body_inertias_pinocchio", "check_inertias"]

# Relative tolerance on masses and inertias (absolute floors below): the two libraries should
# agree to rounding (≈ 1e-12); 1e-6 leaves room for MuJoCo's eigen-decomposition of the inertia.
MASS_RTOL = 1e-6
_MASS_ATOL = 1e-9      # kg
_COM_ATOL = 1e-6       # m
_INERTIA_ATOL = 1e-10  # kg m^2


def body_inertias_pinocchio(model) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """{joint name: (mass, CoM, 3x3 inertia about the CoM)} of each Pinocchio joint's body
    (fixed links lumped in), in the joint frame."""
    out = {}
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        out[model.names[j]] = (float(inertia.mass), np.array(inertia.lever),
                               np.array(inertia.inertia))
    return out


def body_inertias_mujoco(m: mujoco.MjModel) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """{joint name: (mass, CoM, 3x3 inertia about the CoM)} of each MuJoCo body with one joint,
    its static descendants included, in the body frame (at qpos0: static offsets are constant)."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    children: dict[int, list[int]] = {}
    for b in range(1, m.nbody):
        children.setdefault(int(m.body_parentid[b]), []).append(b)
    out = {}
    for b in range(1, m.nbody):
        if m.body_jntnum[b] == 0:
            continue
        if m.body_jntnum[b] > 1:
            raise ValueError(f"MuJoCo body {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)!r} "
                             "has several joints: no Pinocchio counterpart")
        group, stack = [], [b]
        while stack:  # b and its descendants reached without crossing a joint
            k = stack.pop()
            group.append(k)
            stack.extend(c for c in children.get(k, []) if m.body_jntnum[c] == 0)
        R, p = d.xmat[b].reshape(3, 3), d.xpos[b]
        masses = np.array([m.body_mass[k] for k in group])
        coms = np.array([R.T @ (d.xipos[k] - p) for k in group])
        mass = float(masses.sum())
        com = masses @ coms / mass if mass > 0 else np.zeros(3)
        inertia = np.zeros((3, 3))
        for k, mk, ck in zip(group, masses, coms):
            Rk = R.T @ d.ximat[k].reshape(3, 3)
            r = ck - com
            inertia += Rk @ np.diag(m.body_inertia[k]) @ Rk.T + mk * (r @ r * np.eye(3) - np.outer(r, r))
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.body_jntadr[b]))
        out[name] = (mass, com, inertia)
    return out


def _close(a, b, atol: float, scale: float) -> bool:
    return bool(np.max(np.abs(np.asarray(a) - np.asarray(b))) <= atol + MASS_RTOL * scale)


def check_inertias(pin_model, mj_model: mujoco.MjModel, root_body: int) -> None:
    """Raise ValueError naming the first body whose mass, CoM or inertia differ between the
    Pinocchio model and the MuJoCo model (beyond :data:`MASS_RTOL` and small absolute floors),
    and the two values; also the total masses (MuJoCo: subtree of ``root_body``; None: a fixed
    base, no total)."""
    ref = body_inertias_pinocchio(pin_model)
    sim = body_inertias_mujoco(mj_model)
    missing = sorted(set(ref) ^ set(sim))
    if missing:
        raise ValueError(f"moving bodies without a counterpart (Pinocchio joints vs MuJoCo "
                         f"joints): {missing}")
    for name, (m_ref, c_ref, i_ref) in ref.items():
        m_sim, c_sim, i_sim = sim[name]
        where = f"body of joint {name!r}"
        if not _close(m_ref, m_sim, _MASS_ATOL, m_ref):
            raise ValueError(f"{where}: mass Pinocchio {m_ref:.6g} kg, MuJoCo {m_sim:.6g} kg")
        if not _close(c_ref, c_sim, _COM_ATOL, 0.0):
            raise ValueError(f"{where}: centre of mass Pinocchio {np.round(c_ref, 6)} m, "
                             f"MuJoCo {np.round(c_sim, 6)} m")
        if not _close(i_ref, i_sim, _INERTIA_ATOL, float(np.max(np.abs(i_ref)))):
            raise ValueError(f"{where}: inertia Pinocchio {np.round(i_ref, 8).tolist()} kg m^2, "
                             f"MuJoCo {np.round(i_sim, 8).tolist()} kg m^2")
    if root_body is None:  # a fixed base: the moving bodies are all there is to simulate
        return
    total_pin = float(sum(v[0] for v in ref.values()))
    total_mj = float(mj_model.body_subtreemass[root_body])
    if not _close(total_pin, total_mj, _MASS_ATOL, total_pin):
        raise ValueError(f"total mass: Pinocchio {total_pin:.6g} kg, MuJoCo {total_mj:.6g} kg "
                         "(the simulator would not simulate the controller's robot)")
