cmake_minimum_required(VERSION 3.22)
project(wbid VERSION 0.1.0 LANGUAGES CXX)

# Whole-body inverse dynamics. C++17 core on Pinocchio + dense QP solvers, from their PyPI wheels.
option(WBID_BUILD_PYTHON "Build the nanobind Python module" OFF)
option(WBID_BUILD_TESTS "Build the GoogleTest unit tests" OFF)
option(WBID_BUILD_EXAMPLES "Build the C++ examples" OFF)
option(WBID_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tests only)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND NOT WBID_SANITIZE)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(cmake/cmeel_prefix.cmake)  # finds <site-packages>/cmeel.prefix of the building Python
if(WBID_SANITIZE)
  include(cmake/sanitize.cmake)
endif()

set(Boost_NO_WARN_NEW_VERSIONS ON)
find_package(Eigen3 REQUIRED)
find_package(pinocchio 4 REQUIRED)
find_package(eiquadprog REQUIRED)
include(cmake/daqp.cmake)

add_library(wbid SHARED
  src/robot_model.cpp
  src/robot_state.cpp
  src/linear_rows.cpp
  src/tasks/task.cpp
  src/tasks/posture_task.cpp
  src/tasks/joint_selection.cpp
  src/tasks/frame_task.cpp
  src/tasks/com_task.cpp
  src/tasks/cop_task.cpp
  src/tasks/momentum_task.cpp
  src/tasks/regularization_tasks.cpp
  src/tasks/friction_margin.cpp
  src/tasks/inequality_tasks.cpp
  src/contacts/contact.cpp
  src/contacts/compliant_contact.cpp
  src/contacts/friction_cone.cpp
  src/constraints/joint_limits.cpp
  src/constraints/torque_limits.cpp
  src/formulation.cpp
  src/formulation_levels.cpp
  src/hierarchy.cpp
  src/hierarchy_proximal.cpp
  src/least_squares_active_set.cpp
  src/contact_elimination.cpp
  src/solvers/qp_solver.cpp
  src/solvers/schur_reduction.cpp
  src/solvers/eiquadprog_solver.cpp
  src/solvers/daqp_solver.cpp
  src/solvers/auto_solver.cpp
  src/mpc/convex_mpc.cpp
  src/relaxation.cpp
  src/controller.cpp
  src/controller_relaxed.cpp
  src/controller_hierarchy.cpp
  src/controller_reports.cpp
)
add_library(wbid::wbid ALIAS wbid)
target_include_directories(wbid PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wbid
  PUBLIC Eigen3::Eigen
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers eiquadprog::eiquadprog)
if(WBID_HAVE_DAQP)
  target_link_libraries(wbid PRIVATE wbid_daqp)
  target_compile_definitions(wbid PRIVATE WBID_HAVE_DAQP)
endif()
# No -march=native: the wheels are baseline x86-64; a different Eigen alignment breaks their ABI.
target_compile_options(wbid PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
set_target_properties(wbid PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
if(WBID_SANITIZE)
  wbid_sanitize_pinocchio_sources(src/robot_model.cpp)
endif()
set(WBID_CMEEL_LIB_DIRS "")
foreach(p ${WBID_CMEEL_PREFIXES})
  list(APPEND WBID_CMEEL_LIB_DIRS "${p}/lib")
endforeach()
set_target_properties(wbid PROPERTIES BUILD_RPATH "${WBID_CMEEL_LIB_DIRS}")

# Install layout: a plain CMake install (include/, lib/), or inside the Python package
# (site-packages/wbid/{include,lib}), so that `pip install` also gives C++ users find_package(wbid).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(WBID_BUILD_PYTHON)
  set(WBID_INSTALL_INCLUDEDIR wbid/include)
  set(WBID_INSTALL_LIBDIR wbid)
  set(WBID_INSTALL_CMAKEDIR wbid/lib/cmake/wbid)
  add_subdirectory(bindings/python)
else()
  set(WBID_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR})
  set(WBID_INSTALL_LIBDIR ${CMAKE_INSTALL_LIBDIR})
  set(WBID_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/wbid)
  set_target_properties(wbid PROPERTIES INSTALL_RPATH "${WBID_CMEEL_LIB_DIRS}")
endif()
target_include_directories(wbid PUBLIC $<INSTALL_INTERFACE:${WBID_INSTALL_INCLUDEDIR}>)
install(TARGETS wbid EXPORT wbidTargets
  LIBRARY DESTINATION ${WBID_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${WBID_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${WBID_INSTALL_LIBDIR})
install(DIRECTORY include/wbid DESTINATION ${WBID_INSTALL_INCLUDEDIR})
install(EXPORT wbidTargets NAMESPACE wbid:: DESTINATION ${WBID_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/wbidConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/wbidConfig.cmake
  INSTALL_DESTINATION ${WBID_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wbidConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wbidConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/wbidConfigVersion.cmake
  DESTINATION ${WBID_INSTALL_CMAKEDIR})

if(WBID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(WBID_BUILD_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()
