cmake_minimum_required(VERSION 3.16)
project(asv VERSION 0.1.0 DESCRIPTION "Active Stereo Vision with hand-eye calibration" LANGUAGES C CXX)

option(ASV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ASV_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(ASV_BUILD_PYTHON "Build the Python module in python/ (when pybind11-dev is installed)" ON)
option(ASV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASV_WERROR "Treat warnings as errors (on in CI)" OFF)
# In CI (scripts/build.sh with CI=true): every test must be registered; what one needs and the
# machine lacks (pybind11 for the Python module, opencv-doc's sample pairs) fails the configure step.
option(ASV_REQUIRE_ALL_TESTS "Fail the configure step when a test cannot be registered" OFF)
option(ASV_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang; instruments everything for coverage)" OFF)
# ViSP's real hand-eye recordings, shipped in the repository (data/visp/README.md: provenance).
set(ASV_DATASETS_DIR "${PROJECT_SOURCE_DIR}/data/visp")
# J.-Y. Bouguet's stereo pairs as Debian's opencv-doc installs them (scripts/install-deps.sh).
set(ASV_OPENCV_SAMPLES_DIR "/usr/share/doc/opencv-doc/examples/data" CACHE PATH "OpenCV's sample data (left01.jpg .. right14.jpg)")
if(ASV_REQUIRE_ALL_TESTS AND ASV_BUILD_TESTS AND NOT EXISTS "${ASV_OPENCV_SAMPLES_DIR}/left01.jpg")
  message(FATAL_ERROR "asv: ${ASV_OPENCV_SAMPLES_DIR}/left01.jpg not found (apt install opencv-doc): the stereo-calibration tests need Bouguet's pairs")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# --- dependencies (Debian 12 packages only; scripts/install-deps.sh installs them) ---
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vision visp_detection visp_robot visp_vs
             visp_visual_features visp_io visp_sensor)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)          # LCM 1.3.1 ships no CMake config
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
# The image helpers (image_u8_*) live in a second library that apriltag.pc does not list.
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils REQUIRED HINTS ${APRILTAG_LIBRARY_DIRS})

# --- warnings, applied to our targets only ---
add_library(asv_warnings INTERFACE)
target_compile_options(asv_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(ASV_WERROR)
  target_compile_options(asv_warnings INTERFACE -Werror)
endif()
if(ASV_SANITIZE)
  # UBSan without the four checks that double the instrumented build (lib/calibration/hand_eye.cpp:
  # 34 s of CPU with them, 18 s without, 17 s for ASan alone) and that ASan mostly covers:
  # object-size and null (ASan reports the out-of-bounds or null access itself), alignment (x86
  # reads misaligned scalars; Eigen aligns what it vectorises), pointer-overflow (a wrapped pointer
  # is caught when dereferenced). What ASan cannot see stays: signed overflow, shifts, float casts,
  # array bounds, enum and bool loads, division by zero, unreachable code, missing returns.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=object-size,null,alignment,pointer-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ASV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ASV_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

option(ASV_PCH "Precompile the headers every file of a target includes (compile time only)" ON)
# LLVM's linker where the compiler takes it: the test executables link the static libasv (with
# the sanitizers, instrumented) several times over, and lld does it in a fraction of ld's time.
option(ASV_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
if(ASV_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" ASV_HAVE_LLD)
  if(ASV_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()
include(cmake/precompiled.cmake)

add_subdirectory(lcm_types)
add_subdirectory(lib)
add_subdirectory(app)
if(ASV_BUILD_PYTHON AND NOT ASV_SANITIZE AND NOT ASV_FUZZ)
  add_subdirectory(python)
endif()

if(ASV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ASV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ASV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
