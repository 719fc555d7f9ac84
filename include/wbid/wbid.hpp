#pragma once
// All of wbid's public API (and Eigen's geometry: quaternions, rotations for references).
#include <Eigen/Geometry>

#include "wbid/constraints/joint_limits.hpp"
#include "wbid/constraints/torque_limits.hpp"
#include "wbid/contacts/compliant_contact.hpp"
#include "wbid/contacts/contact.hpp"
#include "wbid/controller.hpp"
#include "wbid/formulation.hpp"
#include "wbid/hierarchy.hpp"
#include "wbid/relaxation.hpp"
#include "wbid/robot_model.hpp"
#include "wbid/robot_state.hpp"
#include "wbid/solvers/qp_solver.hpp"
#include "wbid/mpc/convex_mpc.hpp"
#include "wbid/tasks/com_task.hpp"
#include "wbid/tasks/cop_task.hpp"
#include "wbid/tasks/momentum_task.hpp"
#include "wbid/tasks/frame_task.hpp"
#include "wbid/tasks/friction_margin.hpp"
#include "wbid/tasks/inequality_tasks.hpp"
#include "wbid/tasks/posture_task.hpp"
#include "wbid/tasks/regularization_tasks.hpp"
