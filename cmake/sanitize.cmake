# WBID_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on everything built here, with
# the standard library's and Eigen's bounds assertions (no NDEBUG). Used by scripts/sanitize.
#
# Two things keep it compatible with the Pinocchio wheels and within CI's time:
# - Eigen turns off "malloc is already aligned" under ASan, so memory Pinocchio's prebuilt
#   libraries allocate would be freed with Eigen's hand-made aligned free (a false
#   heap-buffer-overflow): the wheels' value is forced back.
# - UBSan doubles the compile time of the URDF/SRDF parsing unit (Pinocchio's parser templates,
#   Boost's property tree: its own code is thin wrappers): it keeps ASan and the assertions, not
#   UBSan; the rest of wbid gets both. (robot_state.cpp calls the algorithms Pinocchio's wheels
#   hold compiled: nothing of Pinocchio's is instantiated there.)
# - scripts/sanitize builds in unity batches (CMAKE_UNITY_BUILD): Eigen's templates are compiled
#   once per batch instead of once per file, a quarter less CPU on this -O0 build.
set(WBID_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(${WBID_SANITIZERS} -O0 -g1 -D_GLIBCXX_ASSERTIONS -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
add_link_options(${WBID_SANITIZERS})

function(wbid_sanitize_pinocchio_sources)
  set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined)
endfunction()
