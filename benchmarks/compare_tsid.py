"""Side-by-side control-step time and torque agreement: wbid vs TSID (figures, not a test).

    OMP_NUM_THREADS=1 python benchmarks/compare_tsid.py [--steps 6000] [--json out.json] [--markdown]

Runs in one process when both `wbid` and `tsid` import: `bash benchmarks/setup_tsid.sh` makes
such a venv (TSID 1.10 built against wbid's Pinocchio, wbid linked in), then
`OMP_NUM_THREADS=1 ../tsid-venv/bin/python benchmarks/compare_tsid.py --markdown` prints the
README's table. Otherwise run it once per venv and compare the saved files:

    python benchmarks/compare_tsid.py --only wbid --save /tmp/wbid.npz    # wbid venv
    python benchmarks/compare_tsid.py --only tsid --save /tmp/tsid.npz    # TSID venv
    python benchmarks/compare_tsid.py --load /tmp/wbid.npz /tmp/tsid.npz  # any venv with numpy

A peer that does not import is skipped ("tsid: not installed, skipped").

Problems (identical definitions in both libraries, dt = 1 ms, states prescribed, not simulated):
  hyq_standing   HyQ, 4 point contacts (mu 0.7, 4-facet outer pyramid), CoM task (kp 100, kd 20,
                 w 1, reference fixed), posture (kp 10, kd 2 sqrt 10, w 1e-2, ref "standing"),
                 torque bounds = URDF effort.
  hyq_crawl      Same plus contact switches, at a crawl's pace (wbid's crawl planner: 0.6 s of CoM
                 shift per step, 0.5 s swing): per foot (lf, rh, rf, lh) the CoM moves in 0.3 s
                 (rest-to-rest quintic) to 4 cm inside the diagonal edge of the other feet's
                 support triangle, the foot is released for 0.5 s and tracked by a swing position
                 task (kp 100, kd 20, w 1, 5 cm lift), the CoM moves back in 0.3 s; the base
                 follows the CoM reference.
  hyq_crawl_fast (--problems) the previous harness crawl's timing, a stress case: 0.1 s
                 (quintic) shifts to the triangle's centroid (up to 12 g of CoM acceleration, the
                 torque limits bind in every four-foot phase) and 0.3 s swings.
  talos_standing Talos, two 6D sole contacts (4 corners of a 0.2 x 0.1 m rectangle each), CoM
                 fixed + posture (ref "half_sitting"), torque bounds.
  talos_sway     Same with a sinusoidal CoM y reference (5 cm, 0.5 Hz, feed-forward vel/acc); the
                 base follows it.
States: q = reference + 1e-3 rad sin(pi t) on every joint (+ the base offset in the moving
problems), v its time derivative: the same (q, v) sequence is fed to both libraries.

Matched QP: both libraries solve min sum_i w_i ||A_i x - b_i||^2 + regularisation subject to the
floating-base dynamics rows, the contact rows (no drift gains), friction pyramids with a total
normal-force bound in [0, 1e4] N per contact, and torque bounds (TSID's cost is 1/2 of this, the
same minimiser). TSID adds 1e-8 I to its Hessian (eiquadprog solver), i.e. 1e-8 per variable in
wbid's scaling; so wbid uses acceleration_regularization = 1e-8 and
  HyQ:   wbid force_regularization 1e-7 (m g)² (wbid's is dimensionless: forces per m g)
         = TSID ContactPoint force-regularisation
         task with weight vector (1, 1, 1) and weight 9e-8, + TSID's 1e-8 Hessian term;
  Talos: wbid force_regularization 1e-8 (m g)² = TSID's Hessian term alone (TSID's Contact6d
         regularises the 6D wrench, not the corner forces, so its task weight is set to 0).
Timing: wbid `sol.timings.total` (C++ update + build + solve) and the Python wall time of
Controller.step; TSID: perf_counter around computeProblemData + solver.solve (Python calls).
The two libraries alternate in blocks of steps so both see the same machine load; the first step
of each block is run but not timed (the other library's block left the cache cold: 60-100 µs for
wbid, a harness artefact that would otherwise be 0.4 % of the steps with blocks of 250).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import pathlib
import platform
import sys
import time

import numpy as np

DT = 1e-3
MU = 0.7
FMAX = 1e4
COM_KP, COM_KD = 100.0, 20.0
POSTURE_KP, POSTURE_KD, POSTURE_W = 10.0, 2.0 * math.sqrt(10.0), 1e-2
SWING_KP, SWING_KD = 100.0, 20.0
SOLE_LENGTH, SOLE_WIDTH = 0.2, 0.1
HYQ_FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
CRAWL_ORDER = ["lf_foot", "rh_foot", "rf_foot", "lh_foot"]
TALOS_SOLES = ["left_sole_link", "right_sole_link"]
ACC_REG = 1e-8           # = TSID's Hessian regularisation (wbid scaling)
WBID_SOLVER = ["eiquadprog"]  # set by --wbid-solver
TSID_HESSIAN_REG = 1e-8  # DEFAULT_HESSIAN_REGULARIZATION in TSID's eiquadprog solvers
PROBLEMS = ["hyq_standing", "hyq_crawl", "talos_standing", "talos_sway"]
OPTIONAL_PROBLEMS = ["hyq_crawl_fast"]  # run with --problems
# Crawl timings [s] and CoM targets (margin [m] inside the support triangle; None: its centroid).
CRAWLS = {"hyq_crawl": {"shift": 0.3, "swing": 0.5, "margin": 0.04},
          "hyq_crawl_fast": {"shift": 0.1, "swing": 0.3, "margin": None}}
# The two stance feet that are diagonal to each other when a foot swings.
DIAGONAL = {"lf_foot": ("lh_foot", "rf_foot"), "rh_foot": ("lh_foot", "rf_foot"),
            "rf_foot": ("lf_foot", "rh_foot"), "lh_foot": ("lf_foot", "rh_foot")}


def _import(name):
    try:
        return __import__(name)
    except Exception as exc:  # ImportError, or a loader error from a mismatched build
        return exc


# ---------------------------------------------------------------- shared problem description
def robots_dir() -> pathlib.Path:
    for entry in sys.path:
        d = pathlib.Path(entry) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if d.is_dir():
            return d
    raise RuntimeError("example-robot-data not found (pip install example-robot-data)")


class Scenario:
    """Everything both libraries share: model files, reference state, schedule, references."""

    def __init__(self, name: str):
        import pinocchio as pin

        self.name = name
        self.robot = "hyq" if name.startswith("hyq") else "talos"
        d = robots_dir()
        if self.robot == "hyq":
            self.urdf = str(d / "hyq_description/robots/hyq_no_sensors.urdf")
            self.srdf = str(d / "hyq_description/srdf/hyq.srdf")
            self.ref_name = "standing"
            self.contacts = HYQ_FEET
            self.force_reg = 1e-7
        else:
            self.urdf = str(d / "talos_data/robots/talos_reduced.urdf")
            self.srdf = str(d / "talos_data/srdf/talos.srdf")
            self.ref_name = "half_sitting"
            self.contacts = TALOS_SOLES
            self.force_reg = 1e-8
        self.package_dirs = [str(d.parent.parent), str(d)]
        model = pin.buildModelFromUrdf(self.urdf, pin.JointModelFreeFlyer())
        pin.loadReferenceConfigurations(model, self.srdf, False)
        self.q0 = model.referenceConfigurations[self.ref_name].copy()
        data = model.createData()
        pin.framesForwardKinematics(model, data, self.q0)
        self.c0 = pin.centerOfMass(model, data, self.q0).copy()
        self.frames = {f: (data.oMf[model.getFrameId(f)].translation.copy(),
                           data.oMf[model.getFrameId(f)].rotation.copy()) for f in self.contacts}
        self.nq, self.nv = model.nq, model.nv
        self.na = model.nv - 6
        self.tau_max = np.array(model.effortLimit[6:])
        self.base_R = pin.Quaternion(self.q0[6], *self.q0[3:6]).toRotationMatrix()

    # Contact schedule: the foot in swing at step k (None: all contacts). Per foot: the CoM
    # shifts into the support triangle of the other feet, the foot swings, the CoM shifts back.
    def _crawl_phase(self, k: int):
        """(foot, phase, time in phase) of the crawl at step k."""
        sh, sw = CRAWLS[self.name]["shift"], CRAWLS[self.name]["swing"]
        n_sh, n_sw = round(sh / DT), round(sw / DT)
        period = 2 * n_sh + n_sw
        foot, j = CRAWL_ORDER[(k // period) % 4], k % period
        if j < n_sh:
            return foot, "shift", j * DT
        if j < n_sh + n_sw:
            return foot, "swing", (j - n_sh) * DT
        return foot, "back", (j - n_sh - n_sw) * DT

    def swing_foot(self, k: int):
        if self.name not in CRAWLS:
            return None
        foot, phase, _ = self._crawl_phase(k)
        return foot if phase == "swing" else None

    def com_target(self, foot: str) -> np.ndarray:
        """Where the CoM goes before `foot` swings (xy offset from c0)."""
        stance = {f: self.frames[f][0][:2] for f in HYQ_FEET if f != foot}
        margin = CRAWLS[self.name]["margin"]
        if margin is None:  # the triangle's centroid
            return np.mean(list(stance.values()), axis=0) - self.c0[:2]
        # The closest point to c0 at `margin` inside the triangle's diagonal edge (the edge between
        # the two stance feet diagonal to each other), as wbid's crawl planner does.
        a, b = (stance[f] for f in DIAGONAL[foot])
        apex = next(p for f, p in stance.items() if f not in DIAGONAL[foot])
        n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
        n *= np.sign(n @ (apex - a))
        return max(0.0, margin - n @ (self.c0[:2] - a)) * n

    def com_reference(self, k: int):
        t = k * DT
        p, v, a = self.c0.copy(), np.zeros(3), np.zeros(3)
        if self.name == "talos_sway":
            amp, w = 0.05, 2 * math.pi * 0.5
            p[1] += amp * math.sin(w * t)
            v[1] = amp * w * math.cos(w * t)
            a[1] = -amp * w * w * math.sin(w * t)
        elif self.name in CRAWLS:
            foot, phase, tp = self._crawl_phase(k)
            T = CRAWLS[self.name]["shift"]
            delta = np.r_[self.com_target(foot), 0.0]
            if phase == "swing":
                s, ds, dds = 1.0, 0.0, 0.0
            else:  # rest-to-rest quintic, out then back
                x = tp / T
                s = x ** 3 * (10 - 15 * x + 6 * x * x)
                ds = 30 * x * x * (1 - x) ** 2 / T
                dds = 60 * x * (1 - x) * (1 - 2 * x) / T ** 2
                if phase == "back":
                    s, ds, dds = 1 - s, -ds, -dds
            p, v, a = self.c0 + s * delta, ds * delta, dds * delta
        return p, v, a

    def swing_reference(self, k: int, foot: str):
        p0 = self.frames[foot][0]
        _, _, tp = self._crawl_phase(k)
        h, T = 0.05, CRAWLS[self.name]["swing"]
        x = tp / T
        p = p0 + np.array([0, 0, h * math.sin(math.pi * x)])
        v = np.array([0, 0, h * math.pi * math.cos(math.pi * x) / T])
        a = np.array([0, 0, -h * math.pi ** 2 * math.sin(math.pi * x) / T ** 2])
        return p, v, a

    def state(self, k: int):
        t = k * DT
        q = self.q0.copy()
        v = np.zeros(self.nv)
        q[7:] += 1e-3 * math.sin(math.pi * t)
        v[6:] = 1e-3 * math.pi * math.cos(math.pi * t)
        if self.name == "talos_sway" or self.name in CRAWLS:  # the base follows the CoM reference
            p, dp, _ = self.com_reference(k)
            q[0:2] += (p - self.c0)[0:2]
            v[0:3] = self.base_R.T @ np.array([dp[0], dp[1], 0.0])  # LOCAL base velocity
        return q, v


# ---------------------------------------------------------------- wbid
class WbidRunner:
    name = "wbid"

    def __init__(self, sc: Scenario, wbid):
        self.sc, self.wbid = sc, wbid
        robot = wbid.RobotModel.from_urdf(sc.urdf, wbid.BaseType.FreeFlyer, sc.package_dirs)
        robot.load_srdf(sc.srdf, sc.package_dirs)
        s = wbid.ControllerSettings()
        s.formulation = wbid.FormulationType.Reduced
        s.solver = WBID_SOLVER[0]
        s.acceleration_regularization = ACC_REG
        # wbid's force regularisation is dimensionless (forces in units of the robot's weight m g):
        # TSID's absolute weight (N⁻²) is wbid's over (m g)².
        weight = robot.mass * float(np.linalg.norm(robot.gravity))
        s.force_regularization = sc.force_reg * weight**2
        s.torque_limits = True
        self.ctrl = wbid.Controller(robot, s)
        self.com = wbid.CoMTask(weight=1.0, kp=COM_KP, kd=COM_KD)
        self.posture = wbid.PostureTask(robot, weight=POSTURE_W, kp=POSTURE_KP, kd=POSTURE_KD)
        self.posture.set_reference_from_configuration(sc.q0)
        self.ctrl.add_task(self.com)
        self.ctrl.add_task(self.posture)
        cone = wbid.FrictionCone(MU, 4, wbid.ConeApproximation.Outer)
        self.contacts, self.swing = {}, {}
        for f in sc.contacts:
            if sc.robot == "hyq":
                c = wbid.PointContact(robot, f, mu=MU)
            else:
                c = wbid.SurfaceContact(robot, f, SOLE_LENGTH, SOLE_WIDTH, mu=MU)
            c.friction_cone = cone
            c.set_normal_force_bounds(0.0, FMAX)
            c.set_drift_gains(0.0, 0.0)
            c.set_reference(*sc.frames[f])
            self.contacts[f] = c
            self.ctrl.add_contact(c)
            if sc.name in CRAWLS:
                self.swing[f] = wbid.FrameTask(robot, f, name="swing:" + f, weight=1.0,
                                               type=wbid.FrameTaskType.Position,
                                               axes=wbid.Axes.World, kp=SWING_KP, kd=SWING_KD)
        self.in_swing = None

    def dims(self):
        qp = self.ctrl.qp
        return int(qp.g.size), int(qp.b.size), int(qp.l.size)

    def step(self, k, q, v):
        sc = self.sc
        foot = sc.swing_foot(k)
        if foot != self.in_swing:
            if self.in_swing is not None:
                self.ctrl.remove_task("swing:" + self.in_swing)
                self.ctrl.add_contact(self.contacts[self.in_swing])
            if foot is not None:
                self.ctrl.remove_contact(foot)
                self.ctrl.add_task(self.swing[foot])
            self.in_swing = foot
        self.com.set_reference(*sc.com_reference(k))
        if foot is not None:
            p, dp, ddp = sc.swing_reference(k, foot)
            self.swing[foot].set_reference(p, None, np.r_[dp, 0, 0, 0], np.r_[ddp, 0, 0, 0])
        t0 = time.perf_counter()
        sol = self.ctrl.step(q, v)
        t1 = time.perf_counter()
        tm = sol.timings
        return sol.tau, sol.ok, tm.total, 1e6 * (t1 - t0), (tm.update + tm.build, tm.solve)


# ---------------------------------------------------------------- TSID
class TsidRunner:
    name = "tsid"

    def __init__(self, sc: Scenario, tsid):
        import pinocchio as pin

        self.sc, self.tsid = sc, tsid
        self.robot = tsid.RobotWrapper(sc.urdf, sc.package_dirs, pin.JointModelFreeFlyer(), False)
        self.form = tsid.InverseDynamicsFormulationAccForce("tsid", self.robot, False)
        self.form.computeProblemData(0.0, sc.q0, np.zeros(sc.nv))
        na = self.robot.na
        self.com = tsid.TaskComEquality("com", self.robot)
        self.com.setKp(COM_KP * np.ones(3))
        self.com.setKd(COM_KD * np.ones(3))
        self.form.addMotionTask(self.com, 1.0, 1, 0.0)
        self.posture = tsid.TaskJointPosture("posture", self.robot)
        self.posture.setKp(POSTURE_KP * np.ones(na))
        self.posture.setKd(POSTURE_KD * np.ones(na))
        self.form.addMotionTask(self.posture, POSTURE_W, 1, 0.0)
        ref = tsid.TrajectorySample(na)
        ref.value(sc.q0[7:])
        ref.derivative(np.zeros(na))
        ref.second_derivative(np.zeros(na))
        self.posture.setReference(ref)
        self.actuation = tsid.TaskActuationBounds("torque_bounds", self.robot)
        self.actuation.setBounds(-sc.tau_max, sc.tau_max)
        self.form.addActuationTask(self.actuation, 1.0, 0, 0.0)
        self.com_ref = tsid.TrajectorySample(3)
        self.contacts, self.swing, self.swing_ref = {}, {}, {}
        normal = np.array([0.0, 0.0, 1.0])
        for f in sc.contacts:
            if sc.robot == "hyq":
                c = tsid.ContactPoint(f, self.robot, f, normal, MU, 0.0, FMAX)
                c.useLocalFrame(False)
                c.setRegularizationTaskWeightVector(np.ones(3))
                self.reg_weight = sc.force_reg - TSID_HESSIAN_REG
                kdim = 3
            else:
                lx, ly = SOLE_LENGTH / 2, SOLE_WIDTH / 2
                pts = np.array([[lx, lx, -lx, -lx], [ly, -ly, ly, -ly], [0.0, 0.0, 0.0, 0.0]])
                c = tsid.Contact6d(f, self.robot, f, pts, normal, MU, 0.0, FMAX)
                self.reg_weight = sc.force_reg - TSID_HESSIAN_REG  # = 0: Hessian term only
                kdim = 6
            c.setKp(np.zeros(kdim))
            c.setKd(np.zeros(kdim))
            M = pin.SE3(sc.frames[f][1], sc.frames[f][0])
            c.setReference(M)
            self.contacts[f] = c
            self.form.addRigidContact(c, self.reg_weight, 1.0, 0)
            if sc.name in CRAWLS:
                task = tsid.TaskSE3Equality("swing:" + f, self.robot, f)
                task.setKp(SWING_KP * np.ones(6))
                task.setKd(SWING_KD * np.ones(6))
                task.setMask(np.array([1.0, 1, 1, 0, 0, 0]))
                task.useLocalFrame(False)
                self.swing[f] = task
                self.swing_ref[f] = tsid.TrajectorySample(12, 6)
        self.solver = tsid.SolverHQuadProgFast("eiquadprog-fast")
        self.solver.resize(self.form.nVar, self.form.nEq, self.form.nIn)
        self.in_swing = None
        self.pin, self.model = pin, self.robot.model()
        self.pdata = self.model.createData()

    def dims(self):
        return int(self.form.nVar), int(self.form.nEq), int(self.form.nIn)

    def step(self, k, q, v):
        sc, pin = self.sc, self.pin
        foot = sc.swing_foot(k)
        if foot != self.in_swing:
            if self.in_swing is not None:
                self.form.removeTask("swing:" + self.in_swing, 0.0)
                self.form.addRigidContact(self.contacts[self.in_swing], self.reg_weight, 1.0, 0)
            if foot is not None:
                self.form.removeRigidContact(foot, 0.0)
                self.form.addMotionTask(self.swing[foot], 1.0, 1, 0.0)
            self.in_swing = foot
        p, dp, ddp = sc.com_reference(k)
        self.com_ref.value(p)
        self.com_ref.derivative(dp)
        self.com_ref.second_derivative(ddp)
        self.com.setReference(self.com_ref)
        if foot is not None:
            # TSID's SE3 task uses the SE3 log error: give it the foot's current rotation as the
            # reference rotation so that its linear error is exactly p_ref - p (as in wbid).
            pin.framesForwardKinematics(self.model, self.pdata, q)
            R = self.pdata.oMf[self.model.getFrameId(foot)].rotation
            p, dp, ddp = sc.swing_reference(k, foot)
            s = self.swing_ref[foot]
            s.value(np.r_[p, R.flatten(order="F")])
            s.derivative(np.r_[dp, 0, 0, 0])
            s.second_derivative(np.r_[ddp, 0, 0, 0])
            self.swing[foot].setReference(s)
        t = k * DT
        t0 = time.perf_counter()
        hqp = self.form.computeProblemData(t, q, v)
        t1 = time.perf_counter()
        out = self.solver.solve(hqp)
        t2 = time.perf_counter()
        tau = self.form.getActuatorForces(out)
        return tau, out.status == 0, None, 1e6 * (t2 - t0), (1e6 * (t1 - t0), 1e6 * (t2 - t1))

    def binding_overhead_us(self, n=20000):
        """Rough cost of the boost.python boundary of the two timed calls: two numpy -> Eigen
        vector arguments (like q, v) and two returned objects (like HQPDatas / HQPOutput)."""
        s = self.tsid.TrajectorySample(self.sc.nq)
        q = self.sc.q0.copy()
        out = self.solver.solve(self.form.computeProblemData(0.0, self.sc.q0, np.zeros(self.sc.nv)))
        t_in, t_out = [], []
        for _ in range(n):
            t0 = time.perf_counter()
            s.value(q)
            t1 = time.perf_counter()
            self.form.getAccelerations(out)
            t2 = time.perf_counter()
            t_in.append(t1 - t0)
            t_out.append(t2 - t1)
        return 1e6 * (2 * np.median(t_in) + 2 * np.median(t_out))


# ---------------------------------------------------------------- driver
def run_problem(name, libs, steps, warmup, block):
    sc = Scenario(name)
    runners = [cls(sc, mod) for cls, mod in libs]
    total = warmup + steps
    rec = {r.name: {"tau": np.zeros((total, sc.na)), "ok": np.zeros(total, bool),
                    "lib_us": np.full(total, np.nan), "wall_us": np.full(total, np.nan),
                    "build_us": np.full(total, np.nan), "solve_us": np.full(total, np.nan)}
           for r in runners}
    states = [sc.state(k) for k in range(total)]
    dims = {}
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for k0 in range(0, total, block):
            for r in runners:  # alternate blocks: both see the same machine load
                R = rec[r.name]
                for k in range(k0, min(k0 + block, total)):
                    q, v = states[k]
                    tau, ok, lib_us, wall_us, parts = r.step(k, q, v)
                    R["tau"][k], R["ok"][k], R["wall_us"][k] = tau, ok, wall_us
                    if lib_us is not None:
                        R["lib_us"][k] = lib_us
                    if parts is not None:
                        R["build_us"][k], R["solve_us"][k] = parts
                    if k == 0:  # all contacts active at k == 0 in every problem
                        dims[r.name] = r.dims()
                    if k == k0:  # not timed: the other library's block left the cache cold
                        for key in ("lib_us", "wall_us", "build_us", "solve_us"):
                            R[key][k] = np.nan
    finally:
        if gc_was:
            gc.enable()
    for r in runners:
        rec[r.name]["dims"] = np.array(dims.get(r.name, (0, 0, 0)))
        if isinstance(r, TsidRunner):
            rec[r.name]["overhead_us"] = np.array(r.binding_overhead_us())
    for R in rec.values():
        for key in ("tau", "ok", "lib_us", "wall_us", "build_us", "solve_us"):
            R[key] = R[key][warmup:]
    return rec


def stats(x):
    x = np.asarray(x)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan")
    return float(np.median(x)), float(np.percentile(x, 99))


def report(results, load):
    rows = []
    hdr = (f"{'problem':15} {'lib':5} {'n/eq/in':>9} {'C++ med':>8} {'C++ p99':>8} {'py med':>8} "
           f"{'py p99':>8} {'build':>6} {'qp':>6}  fail")
    print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}  "
          f"({os.cpu_count()} cpus, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')})")
    print("times in µs per control step (medians and p99 over the timed steps); build = model "
          "update + QP build (TSID: computeProblemData), qp = solve")
    print(hdr)
    for name, rec in results.items():
        row = {"problem": name}
        for lib in ("wbid", "tsid"):
            if lib not in rec:
                continue
            R = rec[lib]
            dims = "/".join(str(int(x)) for x in R["dims"])
            lm, lp = stats(R["lib_us"])
            wm, wp = stats(R["wall_us"])
            fail = int((~R["ok"]).sum())
            bm, sm = stats(R["build_us"])[0], stats(R["solve_us"])[0]
            parts = f"{bm:6.1f} {sm:6.1f}"
            cpp = f"{lm:8.1f} {lp:8.1f}" if np.isfinite(lm) else f"{'-':>8} {'-':>8}"
            print(f"{name:15} {lib:5} {dims:>9} {cpp} {wm:8.1f} {wp:8.1f} {parts}  {fail}")
            row[lib] = {"dims": dims, "cpp_median_us": lm, "cpp_p99_us": lp,
                        "python_median_us": wm, "python_p99_us": wp, "failures": fail,
                        "steps": int(R["ok"].size), "build_median_us": bm,
                        "solve_median_us": sm}
            if lib == "tsid":
                row[lib]["binding_overhead_est_us"] = float(R["overhead_us"])
        rows.append(row)
    if any("wbid" in r and "tsid" in r for r in rows):
        print()
        print(f"{'problem':15} {'tsid/wbid C++':>13} {'tsid/wbid py':>12} {'p99 ratio py':>12} "
              f"{'tsid bind.':>10} {'max|dtau| Nm':>12} {'med max|dtau|':>13} {'rel':>8}")
        for row, (name, rec) in zip(rows, results.items()):
            if "wbid" not in rec or "tsid" not in rec:
                continue
            w, t = row["wbid"], row["tsid"]
            both = rec["wbid"]["ok"] & rec["tsid"]["ok"]
            d = np.abs(rec["wbid"]["tau"] - rec["tsid"]["tau"])[both]
            per_step = d.max(axis=1) if d.size else np.array([np.nan])
            scale = np.abs(rec["tsid"]["tau"][both]).max() if both.any() else np.nan
            row["tau_max_abs_diff"] = float(per_step.max())
            row["tau_median_step_max_abs_diff"] = float(np.median(per_step))
            row["tau_max_abs"] = float(scale)
            row["ratio_cpp"] = t["python_median_us"] / w["cpp_median_us"]
            row["ratio_python"] = t["python_median_us"] / w["python_median_us"]
            row["ratio_p99_python"] = t["python_p99_us"] / w["python_p99_us"]
            print(f"{name:15} {row['ratio_cpp']:13.2f} {row['ratio_python']:12.2f} "
                  f"{row['ratio_p99_python']:12.2f} {t['binding_overhead_est_us']:10.1f} "
                  f"{row['tau_max_abs_diff']:12.2e} {row['tau_median_step_max_abs_diff']:13.2e} "
                  f"{row['tau_max_abs_diff'] / scale:8.1e}")
        print("tsid/wbid C++: TSID (Python-timed computeProblemData + solve) over wbid's C++ "
              "step time; tsid/wbid py: both timed from Python.\n'tsid bind.' is a rough "
              "estimate of the boost.python boundary cost inside the TSID figure; 'rel' is "
              "max|dtau| over max|tau|.")
    return rows


LABELS = {"hyq_standing": "HyQ standing", "hyq_crawl": "HyQ crawl, contact switches",
          "hyq_crawl_fast": "HyQ fast crawl (stress)", "talos_standing": "Talos standing",
          "talos_sway": "Talos CoM sway"}


def markdown(rows, load):
    """The README's table: both libraries timed the same way (from Python, the call around each
    library's step), median and p99 ratios, the torque agreement and the load."""
    print(f"\nload {load[0]:.2f} (1 min average at the start)\n")
    print("| problem | wbid µs (median / p99) | TSID µs (median / p99) | TSID / wbid median | "
          "TSID / wbid p99 | max \\|Δτ\\| N m |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        if "wbid" not in row or "tsid" not in row:
            continue
        w, t = row["wbid"], row["tsid"]
        print(f"| {LABELS.get(row['problem'], row['problem'])} | {w['python_median_us']:.1f} / "
              f"{w['python_p99_us']:.1f} | {t['python_median_us']:.1f} / {t['python_p99_us']:.1f} | "
              f"{row['ratio_python']:.2f} | {row['ratio_p99_python']:.2f} | {row['tau_max_abs_diff']:.1e} |")


def save(path, results, load_avg):
    flat = {"meta|run|load": np.array(load_avg)}
    for name, rec in results.items():
        for lib, R in rec.items():
            for key, val in R.items():
                flat[f"{name}|{lib}|{key}"] = val
    np.savez(path, **flat)


def load(paths):
    results, loads = {}, []
    for path in paths:
        with np.load(path) as z:
            for k in z.files:
                name, lib, key = k.split("|")
                if name == "meta":
                    loads.append(z[k])
                    continue
                results.setdefault(name, {}).setdefault(lib, {})[key] = z[k]
    la = tuple(np.max(loads, axis=0)) if loads else os.getloadavg()
    return {n: results[n] for n in PROBLEMS + OPTIONAL_PROBLEMS if n in results}, la


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000, help="timed steps per problem")
    parser.add_argument("--warmup", type=int, default=200)
    parser.add_argument("--block", type=int, default=250, help="steps per alternation block")
    parser.add_argument("--problems", nargs="*", default=PROBLEMS,
                        choices=PROBLEMS + OPTIONAL_PROBLEMS)
    parser.add_argument("--only", choices=["wbid", "tsid"])
    parser.add_argument("--wbid-solver", default="auto",
                        help="wbid's QP backend (default: wbid's default, as the README's table; "
                             "eiquadprog: the same solver as TSID's)")
    parser.add_argument("--markdown", action="store_true",
                        help="print the README's table (both libraries timed from Python)")
    parser.add_argument("--save", help="write the raw results (npz)")
    parser.add_argument("--load", nargs="+", help="compare saved npz files instead of running")
    parser.add_argument("--json", help="write the summary table (json)")
    args = parser.parse_args()
    WBID_SOLVER[0] = args.wbid_solver
    if os.environ.get("OMP_NUM_THREADS") != "1":
        print("warning: OMP_NUM_THREADS is not 1 (TSID's OpenMP threads cost tail latency)")
    la = os.getloadavg()
    if args.load:
        results, la = load(args.load)  # the highest load seen by the saved runs
    else:
        libs = []
        # Import TSID first: its libpinocchio is then the one wbid's module binds to as well.
        for lib, cls in (("tsid", TsidRunner), ("wbid", WbidRunner)):
            if args.only and lib != args.only:
                continue
            mod = _import(lib)
            if isinstance(mod, Exception):
                print(f"{lib}: not installed, skipped")
                print(f"  ({type(mod).__name__}: {mod})")
                continue
            libs.append((cls, mod))
        libs.sort(key=lambda x: x[0].name != "wbid")
        if not libs:
            print("nothing to run")
            return
        results = {}
        for name in args.problems:
            results[name] = run_problem(name, libs, args.steps, args.warmup, args.block)
        if args.save:
            save(args.save, results, la)
            print(f"written {args.save}")
    rows = report(results, la)
    print(f"uptime load now: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.markdown:
        markdown(rows, la)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": platform.processor() or platform.machine(),
                       "cpus": os.cpu_count(), "load_start": la, "rows": rows}, f, indent=1)
        print(f"written {args.json}")


if __name__ == "__main__":
    main()
