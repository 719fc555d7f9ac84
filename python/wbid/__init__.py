"""wbid: whole-body inverse dynamics for legged robots.

A QP-based task-space inverse-dynamics controller: state tasks (CoM, frames, posture, forces),
contacts and limits, then call ``Controller.step(q, v)`` once per control tick to get the joint
torques. Conventions are Pinocchio's (q = [p, quat xyzw, joints], v = [v_base LOCAL,
omega LOCAL, joints]).

    import wbid
    robot = wbid.load_robot("hyq")
    controller = wbid.Controller(robot)
    ...
    solution = controller.step(q, v)
    if solution.ok:
        send(solution.tau)
"""

from ._wbid import (  # noqa: F401
    ActiveConstraint,
    Axes,
    BandTask,
    BaseType,
    CapturePointRegionTask,
    CoMForceTask,
    CoMTask,
    CoPTask,
    CompliantContact,
    ConeApproximation,
    Contact,
    ContactSet,
    ContactForceTask,
    Constraint,
    Controller,
    ConvexMpc,
    ConvexMpcSettings,
    ControllerSettings,
    ForceRegularization,
    ForceWeighting,
    FormulationType,
    FrameTask,
    FrameTaskType,
    FrictionCone,
    FrictionMarginTask,
    HierarchyLevel,
    HierarchySolver,
    JointLimits,
    JointLimitSettings,
    JointRangeTask,
    CoMRegionTask,
    LevelReport,
    LinearRows,
    MomentumTask,
    PointContact,
    PostureTask,
    QpProblem,
    QpResult,
    QpSolver,
    QpStatus,
    RelativeFrameTask,
    RelaxationSettings,
    RobotModel,
    RobotState,
    Solution,
    SolveStatus,
    SurfaceContact,
    Task,
    Timings,
    TorqueLimits,
    TorqueTask,
    TrackingTask,
    available_solvers,
    default_solver,
    make_solver,
)
from .loading import load_robot  # noqa: F401
from .python_task import PythonConstraint, PythonTask  # noqa: F401

__version__ = "0.1.0"
