# The build itself refuses an include against the layers: a file compiled with rolypoly_mesh's
# include folder finds mesh/read_limits.h (the control) and does not find slicer/plate.h.
#   cmake -DCXX=<compiler> -DINCLUDE_DIR=<build>/include/rolypoly_mesh -DWORK=<dir> -P ...
cmake_minimum_required(VERSION 3.22)
file(MAKE_DIRECTORY ${WORK})
file(WRITE ${WORK}/allowed.cpp "#include \"mesh/read_limits.h\"\n")
file(WRITE ${WORK}/against.cpp "#include \"slicer/plate.h\"\n")
execute_process(COMMAND ${CXX} -std=c++20 -fsyntax-only -I${INCLUDE_DIR} ${WORK}/allowed.cpp
                RESULT_VARIABLE allowed ERROR_VARIABLE allowed_err)
if(NOT allowed EQUAL 0)
  message(FATAL_ERROR "the control include failed: ${allowed_err}")
endif()
execute_process(COMMAND ${CXX} -std=c++20 -fsyntax-only -I${INCLUDE_DIR} ${WORK}/against.cpp
                RESULT_VARIABLE against ERROR_VARIABLE against_err)
if(against EQUAL 0)
  message(FATAL_ERROR "mesh's include folder lets a file include slicer/plate.h")
endif()
if(NOT against_err MATCHES "slicer/plate.h")
  message(FATAL_ERROR "the include failed for another reason: ${against_err}")
endif()
message(STATUS "an include of slicer/plate.h from the mesh layer does not build, as it should")
