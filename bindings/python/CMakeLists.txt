# nanobind module wbid._wbid. This TU sees only wbid's public (Eigen-only) headers.
find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_wbid NB_STATIC
  module.cpp
  robot_bindings.cpp
  rows_bindings.cpp
  task_bindings.cpp
  contact_bindings.cpp
  controller_bindings.cpp
  mpc_bindings.cpp)
target_link_libraries(_wbid PRIVATE wbid)

# Installed side by side in site-packages/wbid; the dependencies live in site-packages/cmeel.prefix.
set(WBID_RPATH "$ORIGIN" "$ORIGIN/../cmeel.prefix/lib")
if(DEFINED SKBUILD_STATE AND SKBUILD_STATE STREQUAL "editable")
  list(APPEND WBID_RPATH ${WBID_CMEEL_LIB_DIRS})  # the editable module loads from the build tree
endif()
set_target_properties(_wbid PROPERTIES INSTALL_RPATH "${WBID_RPATH}" BUILD_RPATH "$<TARGET_FILE_DIR:wbid>;${WBID_CMEEL_LIB_DIRS}")
set_target_properties(wbid PROPERTIES INSTALL_RPATH "${WBID_RPATH}")
install(TARGETS _wbid LIBRARY DESTINATION wbid)

# Type stubs for editors and type checkers: wbid/_wbid.pyi beside the module (py.typed is in the
# package's sources).
nanobind_add_stub(_wbid_stub MODULE _wbid OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_wbid.pyi"
  PYTHON_PATH $<TARGET_FILE_DIR:_wbid> DEPENDS _wbid)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_wbid.pyi" DESTINATION wbid)
