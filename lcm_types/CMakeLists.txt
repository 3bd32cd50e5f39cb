# LCM message types (package asv). Debian's LCM 1.3.1 has no CMake support: lcm-gen runs here.
# C++: header-only, one header per struct, in ${CMAKE_CURRENT_BINARY_DIR}/cpp/asv/.
# Java (for lcm-spy): target asv_lcm_java builds asv_types.jar (not part of `all`).
find_program(LCM_GEN lcm-gen REQUIRED)
set(ASV_LCM_TYPES joint_state_t joint_command_t tag_detection_t image_features_t pose_t servo_status_t image_t target_state_t)
set(ASV_LCM_FILES "")
set(ASV_LCM_HEADERS "")
set(ASV_LCM_JAVA "")
foreach(t ${ASV_LCM_TYPES})
  list(APPEND ASV_LCM_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
  list(APPEND ASV_LCM_HEADERS ${CMAKE_CURRENT_BINARY_DIR}/cpp/asv/${t}.hpp)
  list(APPEND ASV_LCM_JAVA ${CMAKE_CURRENT_BINARY_DIR}/java/asv/${t}.java)
endforeach()
add_custom_command(
  OUTPUT ${ASV_LCM_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${CMAKE_CURRENT_BINARY_DIR}/cpp ${ASV_LCM_FILES}
  DEPENDS ${ASV_LCM_FILES}
  COMMENT "lcm-gen --cpp (asv message types)")
add_custom_target(asv_lcm_cpp DEPENDS ${ASV_LCM_HEADERS})
add_library(asv_lcm_types INTERFACE)
add_dependencies(asv_lcm_types asv_lcm_cpp)
target_include_directories(asv_lcm_types SYSTEM INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/cpp)
target_link_libraries(asv_lcm_types INTERFACE PkgConfig::LCM)

find_package(Java COMPONENTS Development)
set(LCM_JAR /usr/share/java/lcm.jar)
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND EXISTS ${LCM_JAR})
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/asv_types.jar
    COMMAND ${CMAKE_COMMAND} -E remove_directory ${CMAKE_CURRENT_BINARY_DIR}/java
    COMMAND ${LCM_GEN} --java --jpath ${CMAKE_CURRENT_BINARY_DIR}/java ${ASV_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${ASV_LCM_JAVA}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${CMAKE_BINARY_DIR}/asv_types.jar -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
    DEPENDS ${ASV_LCM_FILES}
    COMMENT "lcm-gen --java + javac: asv_types.jar for lcm-spy")
  add_custom_target(asv_lcm_java DEPENDS ${CMAKE_BINARY_DIR}/asv_types.jar)
endif()
