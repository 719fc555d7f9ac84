# C++ programs using wbid through find_package. Configure with the prefixes that
# `python -m wbid --cmake-prefix-path` prints (wbid's package and its dependencies):
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH="$(python -m wbid --cmake-prefix-path)"
# Each takes example-robot-data's robots folder as its first argument.
cmake_minimum_required(VERSION 3.22)
project(wbid_example LANGUAGES CXX)
find_package(wbid REQUIRED)

# One control step of HyQ standing; an arm reaching (examples/arm_reach.py's twin); HyQ shifting
# its CoM (examples/quadruped_stand.py's twin); a fixed-rate 1 kHz loop with contact switches and
# its timing distribution.
foreach(example stand_hyq arm_reach quadruped_shift control_loop)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE wbid::wbid)
endforeach()

# C++-only timing of the HyQ step (for profiling).
add_executable(bench_hyq ${CMAKE_CURRENT_SOURCE_DIR}/../../benchmarks/cpp/bench_hyq.cpp)
target_link_libraries(bench_hyq PRIVATE wbid::wbid)
