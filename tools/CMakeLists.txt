# Report files and gnuplot runs shared by the tools.
add_library(dentibot_report_output STATIC common/report_output.cpp common/line_file_writer.cpp)
target_include_directories(dentibot_report_output PUBLIC common)
dentibot_host_target(dentibot_report_output)

# A VTK polyline (the canal's path): dentibot-canal's outputs and the GUI.
if((DENTIBOT_BUILD_ANALYSIS_TOOLS AND DENTIBOT_BUILD_CT_TOOLS) OR DENTIBOT_BUILD_GUI)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel)
  add_library(dentibot_vtk_polyline STATIC common/vtk_polyline.cpp)
  target_include_directories(dentibot_vtk_polyline PUBLIC common)
  target_link_libraries(dentibot_vtk_polyline PUBLIC VTK::CommonCore VTK::CommonDataModel)
  dentibot_host_target(dentibot_vtk_polyline)
endif()

if(DENTIBOT_BUILD_ANALYSIS_TOOLS)
# PTM design analyses: a library (tested in tests/) and the program.
add_library(dentibot_ptm_analysis STATIC ptm-analysis/ptm_analysis.cpp)
target_include_directories(dentibot_ptm_analysis PUBLIC ptm-analysis)
target_link_libraries(dentibot_ptm_analysis PUBLIC dentibot::control ccd::ccd)
dentibot_host_target(dentibot_ptm_analysis)

add_executable(dentibot-ptm-analysis ptm-analysis/main.cpp)
target_link_libraries(dentibot-ptm-analysis PRIVATE dentibot_ptm_analysis dentibot_report_output dentibot_cli)
dentibot_host_target(dentibot-ptm-analysis)
install(TARGETS dentibot-ptm-analysis RUNTIME DESTINATION bin)

# The bench calculator (its ptm-nominal report shares the analyses' geometry code).
add_executable(dentibot-calc
  dentibot-calc/main.cpp
  dentibot-calc/ptm_nominal_report.cpp
)
target_link_libraries(dentibot-calc PRIVATE dentibot::control dentibot_ptm_analysis dentibot_cli)
dentibot_host_target(dentibot-calc)
install(TARGETS dentibot-calc RUNTIME DESTINATION bin)

# The evaluation protocols of SPEC 11.1-11.3 in simulation: a library (tested
# in tests/) and the program.
add_library(dentibot_experiments STATIC experiments/experiments.cpp)
target_include_directories(dentibot_experiments PUBLIC experiments)
target_link_libraries(dentibot_experiments PUBLIC dentibot::sim_root)
dentibot_host_target(dentibot_experiments)
# GCC 12 reports -Wrestrict inside libstdc++'s std::string concatenation when
# it inlines it into these report builders (a false positive of that
# compiler); the check stays on everywhere else.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dentibot_experiments PRIVATE -Wno-restrict)
endif()

add_executable(dentibot-experiments experiments/main.cpp)
target_link_libraries(dentibot-experiments PRIVATE dentibot_experiments dentibot_report_output dentibot_cli)
if(NOT DENTIBOT_SANITIZE)
  # The soak counts operator new; a sanitizer's runtime replaces it itself.
  target_link_libraries(dentibot-experiments PRIVATE dentibot_heap_counter)
  target_compile_definitions(dentibot-experiments PRIVATE DENTIBOT_HEAP_COUNTER)
endif()
dentibot_host_target(dentibot-experiments)
install(TARGETS dentibot-experiments RUNTIME DESTINATION bin)

if(DENTIBOT_BUILD_CT_TOOLS)
# The preoperative CT pipeline (SPEC 9): ITK for reading, filtering and
# Canny, VTK for the surface and its render. A library (tested in tests/)
# and the program; nothing of ITK or VTK reaches the controller's libraries.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKGDCM ITKIOGDCM ITKIOPNG ITKIOTIFF ITKIOImageBase ITKImageGrid ITKImageFilterBase
             ITKThresholding ITKLabelMap ITKConnectedComponents ITKImageFeature ITKImageLabel ITKBinaryMathematicalMorphology
             ITKMathematicalMorphology ITKSmoothing ITKTransform)
include(${ITK_USE_FILE})
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral IOGeometry IOLegacy IOXML
             IOImage RenderingCore RenderingOpenGL2 InteractionStyle)
add_library(dentibot_canal_pipeline STATIC
  canal/canal_pipeline.cpp
  canal/canal_report.cpp
  canal/canal_truth.cpp
  canal/canal_outputs.cpp
  canal/phantom.cpp
  canal/volume_writers.cpp
)
target_include_directories(dentibot_canal_pipeline PUBLIC canal)
target_link_libraries(dentibot_canal_pipeline PUBLIC ${ITK_LIBRARIES} ${VTK_LIBRARIES} dentibot::control dentibot::firmware
                      dentibot::sim_ct dentibot_report_output dentibot_vtk_polyline)
vtk_module_autoinit(TARGETS dentibot_canal_pipeline MODULES ${VTK_LIBRARIES})
dentibot_host_target(dentibot_canal_pipeline)
# The same GCC 12 -Wrestrict false positive as the experiments' reports;
# and at -O3 GCC 12 reports -Warray-bounds inside ITK 5.2's own neighbourhood
# operators (itk::Size<2> indexed by a loop it cannot bound), not in ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dentibot_canal_pipeline PRIVATE -Wno-restrict -Wno-array-bounds)
endif()

add_executable(dentibot-canal canal/main.cpp)
target_link_libraries(dentibot-canal PRIVATE dentibot_canal_pipeline dentibot::sim dentibot_cli)
dentibot_host_target(dentibot-canal)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dentibot-canal PRIVATE -Wno-restrict)
endif()
install(TARGETS dentibot-canal RUNTIME DESTINATION bin)
endif()
endif()

# The bench tool for a real Meca500 (or its emulator).
add_executable(dentibot-arm dentibot-arm/main.cpp)
target_link_libraries(dentibot-arm PRIVATE dentibot::drivers dentibot::firmware dentibot_cli)
dentibot_host_target(dentibot-arm)
install(TARGETS dentibot-arm RUNTIME DESTINATION bin)

# The bench monitor of the robot's CAN bus: a library (tested in tests/) and
# the program, decoding with the drivers' codecs.
add_library(dentibot_canmon STATIC canmon/bus_monitor.cpp canmon/can_frame_bits.cpp)
target_include_directories(dentibot_canmon PUBLIC canmon)
target_link_libraries(dentibot_canmon PUBLIC dentibot::drivers)
dentibot_host_target(dentibot_canmon)

find_path(CANMON_TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
add_executable(dentibot-canmon canmon/main.cpp)
target_include_directories(dentibot-canmon SYSTEM PRIVATE ${CANMON_TOMLPP_INCLUDE_DIR})
target_link_libraries(dentibot-canmon PRIVATE dentibot_canmon dentibot_report_output dentibot::robot_root dentibot_cli)
dentibot_host_target(dentibot-canmon)
install(TARGETS dentibot-canmon RUNTIME DESTINATION bin)

# The receiver of the controller's telemetry: a library (tested in tests/)
# and the program.
add_library(dentibot_telemetry_feed STATIC telemetry/telemetry_feed.cpp)
target_include_directories(dentibot_telemetry_feed PUBLIC telemetry)
target_link_libraries(dentibot_telemetry_feed PUBLIC dentibot::firmware)
dentibot_host_target(dentibot_telemetry_feed)

add_executable(dentibot-telemetry telemetry/main.cpp)
target_link_libraries(dentibot-telemetry PRIVATE dentibot_telemetry_feed dentibot_report_output dentibot::drivers dentibot_cli)
dentibot_host_target(dentibot-telemetry)
install(TARGETS dentibot-telemetry RUNTIME DESTINATION bin)

# The reader of the controller's black box.
add_executable(dentibot-blackbox blackbox/main.cpp)
target_link_libraries(dentibot-blackbox PRIVATE dentibot::blackbox dentibot_report_output dentibot_cli)
dentibot_host_target(dentibot-blackbox)
install(TARGETS dentibot-blackbox RUNTIME DESTINATION bin)
