add_executable(asv_cli
  main.cpp
  common.cpp
  cmd_fk.cpp
  cmd_reconstruct.cpp
  cmd_stereo_calibrate.cpp
  cmd_paper.cpp
  cmd_handeye.cpp
  cmd_poses.cpp
  cmd_track.cpp
  cmd_sim.cpp
  cmd_sim_compare.cpp
  cmd_node.cpp
  cmd_launch.cpp
  cmd_echo.cpp
  cmd_calibrate_sim.cpp
  cmd_camera_joints.cpp
  report/plot.cpp
  report/paper_report.cpp
  report/sim_report.cpp
  report/stereo_report.cpp
  report/track_report.cpp
)
set_target_properties(asv_cli PROPERTIES OUTPUT_NAME asv RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_definitions(asv_cli PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_VERSION="${PROJECT_VERSION}")
target_include_directories(asv_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(asv_cli PRIVATE asv asv_messaging nlohmann_json::nlohmann_json asv_warnings)
# CLI11 and nlohmann/json are most of each command file's compile time: parsed once.
asv_precompile(asv_cli <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Dense> <fstream> <iomanip> <iostream> <map> <string> <vector>
               <visp3/core/vpImage.h>)
