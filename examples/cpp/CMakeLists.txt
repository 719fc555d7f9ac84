# A C++ program using wbid through find_package. Configure with the prefixes that
# `python -m wbid --cmake-prefix-path` prints (wbid's package and its dependencies):
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH="$(python -m wbid --cmake-prefix-path)"
cmake_minimum_required(VERSION 3.22)
project(wbid_example LANGUAGES CXX)
find_package(wbid REQUIRED)
add_executable(stand_hyq stand_hyq.cpp)
target_link_libraries(stand_hyq PRIVATE wbid::wbid)

# C++-only timing of the HyQ step (for profiling).
add_executable(bench_hyq ${CMAKE_CURRENT_SOURCE_DIR}/../../benchmarks/cpp/bench_hyq.cpp)
target_link_libraries(bench_hyq PRIVATE wbid::wbid)
