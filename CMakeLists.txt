cmake_minimum_required(VERSION 3.22)
project(dentibot VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(DENTIBOT_BUILD_TESTS "Build the unit and closed-loop tests" ON)
option(DENTIBOT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(DENTIBOT_BUILD_TOOLS "Build the tools (bench monitor and arm tool, calculator, analyses)" ON)
option(DENTIBOT_BUILD_ANALYSIS_TOOLS "With the tools: the host analyses too (calculator, PTM analyses, experiments)" ON)
# The preoperative CT pipeline (ITK, VTK): a host program, with the analyses,
# never on a target.
if(CMAKE_CROSSCOMPILING)
  set(_dentibot_ct_default OFF)
else()
  set(_dentibot_ct_default ON)
endif()
option(DENTIBOT_BUILD_CT_TOOLS "With the analysis tools: dentibot-canal, the preoperative CT pipeline (ITK, VTK)" ${_dentibot_ct_default})
# The supervision GUI (Qt 6, VTK): a desktop program, never on a target.
option(DENTIBOT_BUILD_GUI "With the tools: dentibot-gui, the supervision GUI (Qt 6, VTK)" ${_dentibot_ct_default})

include(DentibotOptions)

# 32-bit targets (armhf): 64-bit file offsets and inode numbers. Without it
# readdir() fails with EOVERFLOW on a filesystem whose inode numbers need
# more than 32 bits, and the IIO driver could not find its device in
# /sys/bus/iio/devices (seen under qemu-arm on this host's filesystem).
# On 64-bit targets these are the types already.
if(CMAKE_SIZEOF_VOID_P EQUAL 4)
  add_compile_definitions(_FILE_OFFSET_BITS=64)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ccd REQUIRED)   # cmake/Findccd.cmake

add_subdirectory(hal)
add_subdirectory(control)
add_subdirectory(fsm)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(firmware)

# Counts operator new (tools/common/heap_counter.h) in the binaries that
# link it: the zero-allocation tests, bench_sim and dentibot-experiments'
# soak. Never in a product binary.
add_library(dentibot_heap_counter OBJECT tools/common/heap_counter.cpp)
target_include_directories(dentibot_heap_counter PUBLIC tools/common)
dentibot_host_target(dentibot_heap_counter)

if(DENTIBOT_BUILD_TOOLS)
  add_subdirectory(tools)
  add_subdirectory(gui)
endif()

if(DENTIBOT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(DENTIBOT_BUILD_TESTS OR DENTIBOT_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
