# The C++ dependencies come from PyPI wheels, installed under <site-packages>/cmeel.prefix.
# CMake does not search there, so every such prefix of the building Python is prepended to
# CMAKE_PREFIX_PATH (under pip's build isolation that is the temporary build environment).
find_package(Python COMPONENTS Interpreter REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import os, sys; print(';'.join(os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix'))))"
  OUTPUT_VARIABLE WBID_CMEEL_PREFIXES
  OUTPUT_STRIP_TRAILING_WHITESPACE)
list(REMOVE_DUPLICATES WBID_CMEEL_PREFIXES)
list(PREPEND CMAKE_PREFIX_PATH ${WBID_CMEEL_PREFIXES})
message(STATUS "wbid: cmeel prefixes: ${WBID_CMEEL_PREFIXES}")
