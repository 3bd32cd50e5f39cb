# libasv: one folder per room (docs/architecture.md); public headers beside sources.
add_library(asv STATIC
  geometry/quaternion.cpp
  geometry/pose.cpp
  geometry/visp_bridge.cpp
  robot/screw_chain.cpp
  robot/robot_io.cpp
  robot/simulated_arm.cpp
  robot/arm_plant.cpp
  robot/inverse_kinematics.cpp
  camera/camera_model.cpp
  capture/frame_source.cpp
  capture/file_sources.cpp
  capture/devices.cpp
  camera/camera_io.cpp
  camera/lens_distortion.cpp
  camera/camera_formats.cpp
  stereo/general_solution.cpp
  stereo/batch.cpp
  stereo/rig_io.cpp
  paper/reference_setup.cpp
  paper/active_hemisphere.cpp
  paper/pipeline.cpp
  paper/sensitivity.cpp
  paper/study.cpp
  numerics/least_squares.cpp
  calibration/tsai.cpp
  calibration/hand_eye.cpp
  calibration/dataset_io.cpp
  calibration/peers.cpp
  calibration/synthetic.cpp
  calibration/second_camera.cpp
  calibration/stereo_calibration.cpp
  calibration/joint_axis.cpp
  calibration/active_rig.cpp
  calibration/compare.cpp
  calibration/cross_validation.cpp
  calibration/verdict.cpp
  calibration/noise_model_choice.cpp
  io/yaml_fields.cpp
  io/indexed_files.cpp
  vision/target.cpp
  vision/detector.cpp
  vision/pixel_mask.cpp
  vision/target_pose.cpp
  vision/target_finder.cpp
  vision/stream_finder.cpp
  vision/renderer.cpp
  vision/scene.cpp
  vision/scene_options.cpp
  stereo/absolute_orientation.cpp
  stereo/target_pose_stereo.cpp
  json/json.cpp
  servo/active_cameras.cpp
  servo/components.cpp
  sim/active_scenario.cpp
  sim/camera_sim.cpp
  sim/worker.cpp
  servo/pbvs.cpp
  sim/scenario.cpp
  sim/simulation.cpp
  sim/comparison.cpp
  servo/target_filter.cpp
  servo/motion_filter.cpp
  sim/target_motion.cpp
  servo/tracking.cpp
  sim/rig_calibration.cpp
  servo/stereo_images.cpp
  servo/footage_tracker.cpp
  io/quiet_stdout.cpp
)
target_include_directories(asv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${VISP_INCLUDE_DIRS})
target_link_libraries(asv
  PUBLIC ${VISP_LIBRARIES} Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::APRILTAG ${APRILTAG_UTILS_LIBRARY} asv_warnings)
# The batch kernels are hot: full optimisation even in Debug-less builds.
# -fno-math-errno / -fno-trapping-math let sqrt and guarded divisions vectorise; no reassociation.
# (Their flags change predefined macros, so they take no precompiled header.) Not in the sanitizer
# build, where -O3 only costs compile time.
set(asv_hot_sources stereo/batch.cpp vision/scene.cpp camera/lens_distortion.cpp)
if(NOT ASV_SANITIZE)
  set_source_files_properties(${asv_hot_sources} PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
endif()
# The standard library, Eigen and the ViSP image type are parsed once per target, not once per
# file (ASV_PCH; cmake/precompiled.cmake).
asv_precompile(asv <algorithm> <cmath> <functional> <memory> <optional> <sstream> <string> <vector> <Eigen/Dense> <Eigen/Geometry>
               <visp3/core/vpImage.h>)
set_source_files_properties(${asv_hot_sources} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

# LCM lives here only (docs/architecture.md): message codecs, safe decoding and the nodes.
add_library(asv_messaging STATIC
  messaging/channels.cpp
  messaging/wire.cpp
  messaging/codec.cpp
  messaging/lcm_url.cpp
  messaging/node.cpp
  messaging/robot_node.cpp
  messaging/cameras_node.cpp
  messaging/footage_nodes.cpp
  messaging/estimator_node.cpp
  messaging/controller_node.cpp
  messaging/mirror.cpp
  messaging/udpm_guard.cpp
  messaging/message_json.cpp
  messaging/realtime.cpp
  messaging/launcher.cpp
)
target_include_directories(asv_messaging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(asv_messaging PUBLIC asv asv_lcm_types nlohmann_json::nlohmann_json PRIVATE asv_warnings)
asv_precompile(asv_messaging <algorithm> <cmath> <functional> <memory> <optional> <string> <vector> <Eigen/Dense> <lcm/lcm-cpp.hpp>
               <nlohmann/json.hpp>)
