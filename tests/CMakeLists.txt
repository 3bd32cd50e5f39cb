find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(integration)

# The rooms of lib/ include only rooms below them (docs/architecture.md).
add_test(NAME Architecture.RoomsIncludeOnlyRoomsBelow COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/rooms_test.py ${PROJECT_SOURCE_DIR}/lib)

# The README's commands run as written from a clone's layout (build/bin/asv, config/, data/).
add_test(NAME Docs.ReadmeCommandsRunAsWritten COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh $<TARGET_FILE:asv_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.ReadmeCommandsRunAsWritten PROPERTIES TIMEOUT 300 ENVIRONMENT "LCM_DEFAULT_URL=memq://")
