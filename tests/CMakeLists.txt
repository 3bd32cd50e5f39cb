find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(integration)

# The rooms of lib/ include only rooms below them (docs/architecture.md).
add_test(NAME Architecture.RoomsIncludeOnlyRoomsBelow COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/rooms_test.py ${PROJECT_SOURCE_DIR}/lib)

# The README's commands run as written from a clone's layout (build/bin/asv, config/, data/).
add_test(NAME Docs.ReadmeCommandsRunAsWritten COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh $<TARGET_FILE:asv_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.ReadmeCommandsRunAsWritten PROPERTIES TIMEOUT 300 ENVIRONMENT "LCM_DEFAULT_URL=memq://")

# The Python module (python/), against the CLI on the same data (Debian's python3-pytest).
if(TARGET asv_python)
  add_test(NAME Python.ModuleAgainstTheCliAndGroundTruth
           COMMAND ${ASV_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.ModuleAgainstTheCliAndGroundTruth PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${ASV_PYTHON_DIR};ASV_EXE=$<TARGET_FILE:asv_cli>;ASV_SOURCE_DIR=${PROJECT_SOURCE_DIR};LCM_DEFAULT_URL=memq://")
endif()

# Every figure a doc quotes from a run of asv is that run's current output (<!-- figure: ... --> marks).
add_test(NAME Docs.QuotedFiguresAreTheRunsOutput COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_figures_test.py $<TARGET_FILE:asv_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.QuotedFiguresAreTheRunsOutput PROPERTIES TIMEOUT 300 ENVIRONMENT "LCM_DEFAULT_URL=memq://")

# docs/math.md: every equation with the code that implements it, and that code exists.
add_test(NAME Docs.MathNamesCodeThatExists COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/math_doc_test.py ${PROJECT_SOURCE_DIR})
