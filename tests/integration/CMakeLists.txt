add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE asv GTest::gtest_main nlohmann_json::nlohmann_json asv_warnings)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cli_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}" ASV_EXE="$<TARGET_FILE:asv_cli>"
                           ASV_OPENCV_SAMPLES_DIR="${ASV_OPENCV_SAMPLES_DIR}")
add_dependencies(cli_test asv_cli)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")

# Every input file (robot, camera, rig, scenario, paper, pose YAML, camera XML, points CSV, PNG,
# Kalibr grid, LCM log) corrupted byte-wise through every subcommand that reads it, with and without
# --json: exit 0, 2 or 3, never a signal or 1, and one strict-UTF-8 JSON object with --json.
# About 300 runs, ~2 min on two cores; ASV_CORRUPT_FULL=1 runs every corruption (~2600 runs).
add_test(NAME Cli.CorruptedInputFilesNeverCrash
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_inputs_test.py $<TARGET_FILE:asv_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.CorruptedInputFilesNeverCrash PROPERTIES TIMEOUT 600 ENVIRONMENT "LCM_DEFAULT_URL=memq://")

# Four nodes as separate processes over udpm, inside network namespaces the script creates and
# deletes (root and iproute2; never the host's interfaces). Serial: the 100 ms watchdog check and
# the servo run want the two cores to themselves.
add_test(NAME LcmMultiProcess.LaunchConvergesReplayIsIdenticalKillStopsTheRobot
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns launch replay kill)
set_tests_properties(LcmMultiProcess.LaunchConvergesReplayIsIdenticalKillStopsTheRobot PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)
# A hostile client below LCM's API: raw datagrams (garbage, forged messages and fragments) on the
# group while the four nodes servo.
add_test(NAME LcmMultiProcess.HostileUdpDatagramsLeaveTheNodesServoing
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns_hostile hostile)
set_tests_properties(LcmMultiProcess.HostileUdpDatagramsLeaveTheNodesServoing PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)

# Active cameras (each on a pan joint) over the four processes: the gaze and the camera-joint channels.
add_test(NAME LcmMultiProcess.ActiveCamerasLaunchConvergesWithTheCameraJointChannels
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/active.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns_active launch)
set_tests_properties(LcmMultiProcess.ActiveCamerasLaunchConvergesWithTheCameraJointChannels PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)

# Recorded footage (rendered, with its camera file) through the four processes: asv launch --source
# ends with the footage, and the estimator's poses in the lcm-logger log are asv track's.
add_executable(asv_test_render_footage ${PROJECT_SOURCE_DIR}/tests/support/render_footage.cpp)
target_link_libraries(asv_test_render_footage PRIVATE asv asv_warnings)
target_include_directories(asv_test_render_footage PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_test(NAME LcmMultiProcess.RecordedFootageThroughTheFourProcessesGivesAsvTracksPoses
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns_footage footage)
set_tests_properties(LcmMultiProcess.RecordedFootageThroughTheFourProcessesGivesAsvTracksPoses PROPERTIES RUN_SERIAL TRUE TIMEOUT 180
                     ENVIRONMENT "ASV_RENDER_FOOTAGE=$<TARGET_FILE:asv_test_render_footage>")

# A moving target over the four nodes, scored from the truth channel, against the in-process run.
add_test(NAME LcmMultiProcess.MovingTargetTrackedAsInProcess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/conveyor.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns_tracking tracking)
set_tests_properties(LcmMultiProcess.MovingTargetTrackedAsInProcess PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)
# The same with both cameras on pan joints (conveyor_active.yaml): the gaze follows the moving target.
add_test(NAME LcmMultiProcess.MovingTargetWithActiveCamerasTrackedAsInProcess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lcm_netns_test.sh $<TARGET_FILE:asv_cli>
                 ${PROJECT_SOURCE_DIR}/config/scenario/conveyor_active.yaml ${CMAKE_CURRENT_BINARY_DIR}/lcm_netns_tracking_active tracking)
set_tests_properties(LcmMultiProcess.MovingTargetWithActiveCamerasTrackedAsInProcess PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)

# The loop split over two hosts (two namespaces joined by a veth pair), under faults injected with
# nftables: loss, partitions, restarts, clock offsets, and a 60 s soak (bench/lcm_two_hosts.sh: 10 min).
set(two_hosts ${CMAKE_CURRENT_SOURCE_DIR}/lcm_two_hosts_test.sh $<TARGET_FILE:asv_cli>)
add_test(NAME LcmTwoHosts.SplitConvergesUnderLoss
         COMMAND bash ${two_hosts} ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/two_hosts_loss split loss)
add_test(NAME LcmTwoHosts.PartitionStopsTheArmAndServoingResumes
         COMMAND bash ${two_hosts} ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/two_hosts_partition partition)
add_test(NAME LcmTwoHosts.RestartedNodesAreFollowed
         COMMAND bash ${two_hosts} ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/two_hosts_restart restart)
add_test(NAME LcmTwoHosts.ClockOffsetsDoNotMatterAFrozenCameraIsStale
         COMMAND bash ${two_hosts} ${PROJECT_SOURCE_DIR}/config/scenario/default.yaml ${CMAKE_CURRENT_BINARY_DIR}/two_hosts_clock clock)
add_test(NAME LcmTwoHosts.SixtySecondSoakOfAMovingTargetIsFlat
         COMMAND bash ${two_hosts} ${PROJECT_SOURCE_DIR}/config/scenario/circle.yaml ${CMAKE_CURRENT_BINARY_DIR}/two_hosts_soak soak=60)
set_tests_properties(LcmTwoHosts.SplitConvergesUnderLoss LcmTwoHosts.PartitionStopsTheArmAndServoingResumes LcmTwoHosts.RestartedNodesAreFollowed
                     LcmTwoHosts.ClockOffsetsDoNotMatterAFrozenCameraIsStale LcmTwoHosts.SixtySecondSoakOfAMovingTargetIsFlat
                     PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)

# lcm-spy needs our Java types: the jar builds and holds every type with its LCM fingerprint.
add_test(NAME LcmSpy.JavaTypesJarHasEveryType
         COMMAND bash -c "${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target asv_lcm_java >/dev/null && for t in joint_state_t joint_command_t tag_detection_t image_features_t pose_t servo_status_t image_t target_state_t; do javap -cp /usr/share/java/lcm.jar:${CMAKE_BINARY_DIR}/asv_types.jar asv.$t | grep -q LCM_FINGERPRINT || { echo missing $t; exit 1; }; done")
set_tests_properties(LcmSpy.JavaTypesJarHasEveryType PROPERTIES TIMEOUT 300)

add_executable(reliability_test reliability_test.cpp)
target_link_libraries(reliability_test PRIVATE asv_messaging GTest::gtest_main asv_warnings)
target_include_directories(reliability_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(reliability_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}" ASV_EXE="$<TARGET_FILE:asv_cli>")
add_dependencies(reliability_test asv_cli)
gtest_discover_tests(reliability_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")
