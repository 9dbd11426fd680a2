# libFuzzer targets, one a reader (-DROLYPOLY_FUZZ=ON, clang only). The libraries they
# reach get libFuzzer's coverage instrumentation plus ASan and UBSan, so a fuzz build
# tree is a sanitizer tree too; keep it apart from the normal build (build-fuzz).
# Run: build-fuzz/tests/fuzz/fuzz_stl tests/fuzz/corpus/stl -max_total_time=60
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROLYPOLY_FUZZ needs clang (CC=clang CXX=clang++)")
endif()

# Asserts on (-UNDEBUG) whatever the build type: a broken precondition is a finding too.
set(ROLYPOLY_FUZZ_SANITIZERS -UNDEBUG -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
get_property(ROLYPOLY_LIBRARY_TARGETS GLOBAL PROPERTY ROLYPOLY_LIBRARY_TARGETS)
foreach(lib ${ROLYPOLY_LIBRARY_TARGETS} rolypoly_printer)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${ROLYPOLY_FUZZ_SANITIZERS})
  # Whatever links an instrumented library needs the sanitizer runtimes.
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()

set(ROLYPOLY_FUZZ_TARGETS stl obj off ply 3mf mesh_validate profiles gcode_line gcode_file
    printer_reply protocol 3mf_xml design_record)
foreach(target ${ROLYPOLY_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer ${ROLYPOLY_FUZZ_SANITIZERS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE rolypoly_lib rolypoly_printer)
endforeach()
list(TRANSFORM ROLYPOLY_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE ROLYPOLY_FUZZ_EXECUTABLES)
add_custom_target(fuzz_all DEPENDS ${ROLYPOLY_FUZZ_EXECUTABLES})
