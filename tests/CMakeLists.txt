find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary; test files mirror src/ and printer/ and end in _test.cpp.
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER TEST_SOURCES EXCLUDE REGEX "/(bench|fuzz)/")
file(GLOB TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_executable(rolypoly_tests ${TEST_SOURCES} ${TEST_SUPPORT})
target_include_directories(rolypoly_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rolypoly_tests PRIVATE rolypoly_lib rolypoly_printer GTest::gtest GTest::gtest_main)
target_compile_definitions(rolypoly_tests PRIVATE
  ROLYPOLY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  ROLYPOLY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROLYPOLY_CLI_PATH="$<TARGET_FILE:rolypoly>")
add_dependencies(rolypoly_tests rolypoly)
# Integration tests shell out to the CLI, the slicers and pseudo-terminals: run them
# one at a time per test (ctest -j still parallelises across tests).
# Suites whose fixture designs and slices a toy once (SetUpTestSuite) run as one ctest test
# each: as separate processes, every test would repeat the 10–30 s of slicing.
set(ROLYPOLY_SHARED_FIXTURE_SUITES PostprocessPrusaSlicer VerifyPrusaSlicer VerifySlicers SliceCommand
    CuraPlugin WeightPocketPrusaSlicer PartMaterialsSlicers VerifyMaterialsPrusaSlicer)
list(JOIN ROLYPOLY_SHARED_FIXTURE_SUITES ".*:" shared_filter)
gtest_discover_tests(rolypoly_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                     TEST_FILTER "-${shared_filter}.*")
foreach(suite ${ROLYPOLY_SHARED_FIXTURE_SUITES})
  add_test(NAME ${suite}.all COMMAND rolypoly_tests --gtest_filter=${suite}.*)
  set_tests_properties(${suite}.all PROPERTIES TIMEOUT 1200)
endforeach()

if(ROLYPOLY_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ROLYPOLY_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(BENCH_SOURCES)
    # The matrix benchmark measures with the tests' own G-code analysis.
    add_executable(rolypoly_bench ${BENCH_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/gcode_reference.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/support/run_command.cpp)
    target_include_directories(rolypoly_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(rolypoly_bench PRIVATE rolypoly_lib rolypoly_printer benchmark::benchmark)
    target_compile_definitions(rolypoly_bench PRIVATE
      ROLYPOLY_SHARED_MESHES_DIR="${PROJECT_SOURCE_DIR}/../shared/meshes"
      ROLYPOLY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ROLYPOLY_CLI_PATH="$<TARGET_FILE:rolypoly>")
    add_dependencies(rolypoly_bench rolypoly)
  endif()
endif()

# The layers (docs/architecture.md): every include of src/ follows them, and the build refuses
# one that does not.
add_test(NAME Layering.IncludesFollowTheLayers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DLAYERS_FILE=${CMAKE_BINARY_DIR}/layers.cmake
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.cmake)
add_test(NAME Layering.AnIncludeAgainstTheLayersDoesNotBuild
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
                 -DINCLUDE_DIR=${CMAKE_BINARY_DIR}/include/rolypoly_mesh
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layering
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_include_refused.cmake)

# The install, tested from this build (CI builds it from a clean clone): see the script.
add_test(NAME Install.IntoATemporaryPrefixWithTheSourceOutOfReach
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.IntoATemporaryPrefixWithTheSourceOutOfReach PROPERTIES TIMEOUT 600)
