foreach(room geometry robot camera capture stereo paper calibration handeye vision servo stereo_calibration)
  add_executable(${room}_test ${room}_test.cpp)
  target_link_libraries(${room}_test PRIVATE asv GTest::gtest_main asv_warnings)
  target_include_directories(${room}_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${room}_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}"
                             ASV_OPENCV_SAMPLES_DIR="${ASV_OPENCV_SAMPLES_DIR}")
  gtest_discover_tests(${room}_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")
endforeach()
# The arm as a plant is the robot room's too.
target_sources(robot_test PRIVATE arm_plant_test.cpp)

add_executable(tracking_test tracking_test.cpp)
target_link_libraries(tracking_test PRIVATE asv GTest::gtest_main asv_warnings)
target_include_directories(tracking_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(tracking_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}")
gtest_discover_tests(tracking_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")

add_executable(messaging_test messaging_test.cpp footage_nodes_test.cpp)
target_link_libraries(messaging_test PRIVATE asv_messaging GTest::gtest_main asv_warnings)
target_include_directories(messaging_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(messaging_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}")
gtest_discover_tests(messaging_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")

add_executable(active_test active_test.cpp)
target_link_libraries(active_test PRIVATE asv_messaging GTest::gtest_main asv_warnings)
target_include_directories(active_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(active_test PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASV_DATASETS_DIR="${ASV_DATASETS_DIR}")
gtest_discover_tests(active_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "LCM_DEFAULT_URL=memq://")
