# libFuzzer harnesses (clang, ASV_FUZZ=ON; scripts/fuzz.sh builds and runs them from corpus/).
foreach(h pose_yaml camera scenario lcm)
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE asv_messaging)
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${h} PRIVATE ASV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
