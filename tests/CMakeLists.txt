# One doctest binary; CTest sees each TEST_CASE.
find_package(doctest REQUIRED)
include(doctest)
file(GLOB_RECURSE ILP_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp")
list(FILTER ILP_TEST_SOURCES EXCLUDE REGEX "/fixtures/")
list(FILTER ILP_TEST_SOURCES EXCLUDE REGEX "/unit/main\\.cpp$")

# Two drivers. ilp_tests links libilp.so and sees its public headers only, as a host does, so
# every test in it also proves that what it uses is exported. ilp_tests_internal holds the tests
# of internals (they include headers from libilp/src: the solver's stages, RayScene, ...) and
# links the library's objects (ilp_objects) instead of libilp.so, never both: one copy of the
# library's state (the plugin loader's) per process. Plugins link no libilp (the SDK is headers
# only), so loading them into either driver adds no copy. A source goes to the internal driver
# when it, or a header of tests/ it includes, includes a header of libilp/src (IlpUsesInternals).
include(IlpUsesInternals)
set(ILP_TEST_PUBLIC_SOURCES "")
set(ILP_TEST_INTERNAL_SOURCES "")
foreach(src IN LISTS ILP_TEST_SOURCES)
  ilp_uses_internals("${src}" "${CMAKE_CURRENT_SOURCE_DIR}" internal)
  if(internal)
    list(APPEND ILP_TEST_INTERNAL_SOURCES "${src}")
  else()
    list(APPEND ILP_TEST_PUBLIC_SOURCES "${src}")
  endif()
endforeach()

add_executable(ilp_tests unit/main.cpp ${ILP_TEST_PUBLIC_SOURCES})
target_link_libraries(ilp_tests PRIVATE ilp::ilp doctest::doctest nlohmann_json::nlohmann_json
  Eigen3::Eigen embree)
# ILP_TESTS_INTERNAL_OBJECTS_FROM (scripts/sanitize.sh sets it): link ilp_tests_internal from the
# test objects another build tree already compiled (the Release tree of scripts/test.sh) and this
# tree's library objects, instead of compiling the tests again. The sanitizer pass wants the
# library instrumented, not the tests' own code (assertions, reference computations), and the
# driver's compile was 85 of that pass's CPU s. The library's objects come first on the link
# line, so where both define the same inline or template function (the headers of libilp/src the
# tests include), the linker keeps the instrumented copy: no library code runs uninstrumented.
set(ILP_TESTS_INTERNAL_OBJECTS_FROM "" CACHE PATH
  "Build tree whose compiled ilp_tests_internal objects this tree links (empty: compile them here)")
if(ILP_TESTS_INTERNAL_OBJECTS_FROM)
  set(ILP_INTERNAL_OBJECT_DIR "${ILP_TESTS_INTERNAL_OBJECTS_FROM}/tests/CMakeFiles/ilp_tests_internal.dir")
  file(GLOB_RECURSE ILP_INTERNAL_TEST_OBJECTS "${ILP_INTERNAL_OBJECT_DIR}/*.o")
  if(NOT ILP_INTERNAL_TEST_OBJECTS)
    message(FATAL_ERROR "ILP_TESTS_INTERNAL_OBJECTS_FROM: no compiled test objects in ${ILP_INTERNAL_OBJECT_DIR} (build ilp_tests_internal there first)")
  endif()
  set_source_files_properties(${ILP_INTERNAL_TEST_OBJECTS} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
  add_executable(ilp_tests_internal $<TARGET_OBJECTS:ilp_objects> ${ILP_INTERNAL_TEST_OBJECTS})
  get_target_property(ILP_OBJECTS_DEPENDENCIES ilp_objects INTERFACE_LINK_LIBRARIES)
  target_link_libraries(ilp_tests_internal PRIVATE ${ILP_OBJECTS_DEPENDENCIES})
else()
  add_executable(ilp_tests_internal unit/main.cpp ${ILP_TEST_INTERNAL_SOURCES})
  target_link_libraries(ilp_tests_internal PRIVATE ilp_objects doctest::doctest)
  target_include_directories(ilp_tests_internal PRIVATE ${PROJECT_SOURCE_DIR}/libilp/src)
endif()

# main.cpp is doctest's implementation: DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN must come before the
# first #include <doctest/doctest.h> of its translation unit, so it is never merged into a unity
# build (cmake/IlpUnity.cmake).
set_source_files_properties(unit/main.cpp TARGET_DIRECTORY ilp_tests ilp_tests_internal
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set(ILP_TEST_PLUGIN_DIR "${PROJECT_BINARY_DIR}/tests/plugins")
# ILP_CLI_PATH and ILP_PLUGIN_DIR: build-time paths with environment overrides (the sanitizer
# pass points them at the instrumented CLI and plugins), from a generated, force-included header.
get_target_property(ILP_CLI_OUTPUT_NAME ilp_cli OUTPUT_NAME)
set(ILP_TEST_CLI_DEFAULT "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${ILP_CLI_OUTPUT_NAME}")
configure_file(support/test_paths.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/ilp_test_paths.hpp" @ONLY)
# The test driver's own optimisation level, e.g. -Og (empty: the build type's). The library, CLI
# and plugins it tests keep the build type's flags; the driver's code (assertions, doctest,
# reference computations, tinygltf's reader) is a third of the build's compile time and little of
# the suite's run time. GCC takes the last -O, so this overrides CMAKE_CXX_FLAGS_<CONFIG>.
# libilp.so is linked with hidden visibility and -Bsymbolic-functions, so none of the driver's
# copies of shared inline or template code (Eigen's kernels among them) runs inside the library
# whatever this level. ilp_tests_internal links the library's objects after its own, so in the
# Release tree the driver's copies of such code do win there (its tests are small; the sanitizer
# tree links them the other way round, see ILP_TESTS_INTERNAL_OBJECTS_FROM above). scripts/test.sh
# uses -Og: measured on the heaviest test translation unit, 13.9 CPU s against 19.4 at -O1.
set(ILP_TESTS_OPTIMIZATION "" CACHE STRING "Optimisation flag for the test driver only (e.g. -Og); empty: the build type's")
foreach(driver ilp_tests ilp_tests_internal)
  # tests/ for the shared test headers; bench/ for bench_inputs.hpp (header-only, public API):
  # the conformance tests check estimators on the same synthetic inputs the benchmarks time.
  # Only the header is used; bench/ need not be built.
  target_include_directories(${driver} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(${driver} PRIVATE
    ILP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILP_SHARED_SCENES="${PROJECT_SOURCE_DIR}/../shared/scenes"
    ILP_TEST_PLUGIN_DIR="${ILP_TEST_PLUGIN_DIR}")
  target_compile_options(${driver} PRIVATE -include "${CMAKE_CURRENT_BINARY_DIR}/generated/ilp_test_paths.hpp")
  ilp_set_warnings(${driver})
  if(ILP_TESTS_OPTIMIZATION)
    target_compile_options(${driver} PRIVATE ${ILP_TESTS_OPTIMIZATION})
  endif()
endforeach()

# Deliberately broken or foreign plugins for the loader's tests: one module per fixture file.
file(GLOB ILP_TEST_PLUGINS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/plugin/fixtures/*.cpp")
foreach(src ${ILP_TEST_PLUGINS})
  get_filename_component(stem ${src} NAME_WE)
  ilp_add_estimator_plugin(test_plugin_${stem} SOURCES ${src} OUTPUT_DIRECTORY "${ILP_TEST_PLUGIN_DIR}")
  set_target_properties(test_plugin_${stem} PROPERTIES OUTPUT_NAME ${stem})
  # Test code, not code under test: the driver's optimisation level (half the compile at -Og).
  if(ILP_TESTS_OPTIMIZATION)
    target_compile_options(test_plugin_${stem} PRIVATE ${ILP_TESTS_OPTIMIZATION})
  endif()
  add_dependencies(ilp_tests test_plugin_${stem})
endforeach()
add_dependencies(ilp_tests ilp_cli ilp_tests_internal)
foreach(p estimator_direct estimator_pathtrace estimator_opencl)
  if(TARGET ${p})
    add_dependencies(ilp_tests ${p})
  endif()
endforeach()

# CTest keeps test names in a CMake list, which splits at ';': a TEST_CASE named "a; b" would
# become two entries that each match no test and pass without running anything. Refuse them.
foreach(src ${ILP_TEST_SOURCES})
  file(STRINGS "${src}" ILP_SEMICOLON_CASES REGEX "TEST_CASE\\(\"[^\"]*;")
  if(ILP_SEMICOLON_CASES)
    message(FATAL_ERROR "${src}: a TEST_CASE name contains ';', which CTest would split into tests that never run: ${ILP_SEMICOLON_CASES}")
  endif()
endforeach()
doctest_discover_tests(ilp_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
# Label "internal": the sanitizer pass (scripts/sanitize.sh) runs these from its own, instrumented
# build of ilp_tests_internal (the library's code is linked into it, so swapping libilp.so under
# it would change nothing), and the others from this build's driver.
# (A LABELS entry in doctest_discover_tests' PROPERTIES would be overwritten by its own empty
# LABELS, so the label is set by a CTest script run after the discovered tests are added.)
doctest_discover_tests(ilp_tests_internal WORKING_DIRECTORY ${PROJECT_BINARY_DIR} TEST_LIST ilp_tests_internal_TESTS)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/label_internal_tests.cmake"
  "if(ilp_tests_internal_TESTS)\n  set_tests_properties(\${ilp_tests_internal_TESTS} PROPERTIES LABELS internal)\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/label_internal_tests.cmake")

# libilp.so exports only its public API (tests/package/check_exports.sh says what passes); the
# second test proves the check can fail: a fixture library that exports internals, a foreign
# name and a standard-library instantiation must be refused, each of those by name.
add_library(test_export_planted SHARED package/fixtures/export_planted.cpp)
# Not in the fixture plugin folder: the loader tests count the files refused there.
set_target_properties(test_export_planted PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/export_fixture")
target_include_directories(test_export_planted PRIVATE ${PROJECT_SOURCE_DIR}/libilp/include
  "${PROJECT_BINARY_DIR}/libilp/include")
if(ILP_TESTS_OPTIMIZATION)
  target_compile_options(test_export_planted PRIVATE ${ILP_TESTS_OPTIMIZATION})
endif()
add_dependencies(ilp_tests test_export_planted)
add_test(NAME export.libilp_symbols
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_exports.sh" "$<TARGET_FILE:ilp>"
          "${PROJECT_SOURCE_DIR}/libilp/include/ilp")
add_test(NAME export.check_refuses_planted_internals
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_exports_refuses.sh"
          "$<TARGET_FILE:test_export_planted>" "${PROJECT_SOURCE_DIR}/libilp/include/ilp"
          "${CMAKE_CURRENT_SOURCE_DIR}/package/check_exports.sh")
add_test(NAME export.one_copy_of_libilp
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_one_libilp.sh"
          "$<TARGET_FILE:ilp_tests>" "$<TARGET_FILE:ilp_tests_internal>" "$<TARGET_FILE:ilp_cli>"
          "${ILP_PLUGIN_OUTPUT_DIRECTORY}")

# The Python module's pytest suite (tests/python). Without the module, numpy or pytest the entry
# is still there and reports itself skipped, saying what is missing.
set(ILP_PYTEST_MISSING "")
if(NOT TARGET ilp_python)
  set(ILP_PYTEST_MISSING "the ilp Python module is not built (ILP_BUILD_PYTHON off: it needs Python 3 and pybind11, python3-dev pybind11-dev python3-pybind11, and is off under ILP_SANITIZE)")
else()
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy, pytest"
    RESULT_VARIABLE ILP_PYTEST_PROBE OUTPUT_QUIET ERROR_QUIET)
  if(NOT ILP_PYTEST_PROBE EQUAL 0)
    set(ILP_PYTEST_MISSING "${Python3_EXECUTABLE} lacks numpy or pytest (python3-numpy python3-pytest)")
  endif()
endif()
if(ILP_PYTEST_MISSING STREQUAL "")
  add_test(NAME python.pytest
    COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/python"
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ILP_CLI=$<TARGET_FILE:ilp_cli>;PYTHONDONTWRITEBYTECODE=1")
  add_dependencies(ilp_tests ilp_python)
else()
  add_test(NAME python.pytest COMMAND "${CMAKE_COMMAND}" -E echo "python.pytest skipped: ${ILP_PYTEST_MISSING}")
  set_tests_properties(python.pytest PROPERTIES SKIP_REGULAR_EXPRESSION "python.pytest skipped")
endif()

# The Blender add-on in a real Blender, headless (tests/blender): only when `blender` is installed
# (Debian's runs the system Python, which imports the module from the build tree).
find_program(ILP_BLENDER blender)
if(ILP_BLENDER AND TARGET ilp_python)
  add_test(NAME blender.addon_cycles
    COMMAND "${ILP_BLENDER}" -b --factory-startup --python-exit-code 1
            --python "${CMAKE_CURRENT_SOURCE_DIR}/blender/test_addon_cycles.py"
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
  set_tests_properties(blender.addon_cycles PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;BLENDER_USER_SCRIPTS=${PROJECT_BINARY_DIR}/tests/blender-user-scripts")
endif()
