add_executable(asv_bench_stereo stereo_bench.cpp)
set_target_properties(asv_bench_stereo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_stereo PRIVATE asv asv_warnings)
target_compile_definitions(asv_bench_stereo PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_source_files_properties(stereo_bench.cpp PROPERTIES COMPILE_OPTIONS "-O3")

add_executable(asv_bench_handeye handeye_bench.cpp)
set_target_properties(asv_bench_handeye PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_handeye PRIVATE asv asv_warnings)
target_compile_definitions(asv_bench_handeye PRIVATE ASV_DATASETS_DIR="${ASV_DATASETS_DIR}")

add_executable(asv_bench_vision vision_bench.cpp)
set_target_properties(asv_bench_vision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_vision PRIVATE asv asv_warnings)
target_compile_definitions(asv_bench_vision PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The C++ reference of bench/python_bench.py (the Python module's reconstruct against the batch).
add_executable(asv_bench_batch batch_timing.cpp)
set_target_properties(asv_bench_batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_batch PRIVATE asv asv_warnings)

add_executable(asv_bench_handeye_scale handeye_scale.cpp)
set_target_properties(asv_bench_handeye_scale PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_handeye_scale PRIVATE asv asv_warnings)

add_executable(asv_bench_handeye_heldout handeye_heldout.cpp)
set_target_properties(asv_bench_handeye_heldout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_handeye_heldout PRIVATE asv asv_warnings)

add_executable(asv_bench_scene scene_bench.cpp)
set_target_properties(asv_bench_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_scene PRIVATE asv asv_warnings)
target_compile_definitions(asv_bench_scene PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(asv_bench_stereo_calibration stereo_calibration_bench.cpp)
set_target_properties(asv_bench_stereo_calibration PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_stereo_calibration PRIVATE asv asv_warnings)
target_compile_definitions(asv_bench_stereo_calibration PRIVATE ASV_OPENCV_SAMPLES_DIR="${ASV_OPENCV_SAMPLES_DIR}")

add_executable(asv_bench_track track_bench.cpp)
set_target_properties(asv_bench_track PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(asv_bench_track PRIVATE asv asv_warnings)
