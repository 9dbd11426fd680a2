cmake_minimum_required(VERSION 3.22)
project(rolypoly VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# Asserts stay on in release builds: they guard preconditions, and cost little.
set(CMAKE_CXX_FLAGS_RELEASE "-O3" CACHE STRING "" FORCE)
set(CMAKE_C_FLAGS_RELEASE "-O3" CACHE STRING "" FORCE)

option(ROLYPOLY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROLYPOLY_WERROR "Treat warnings as errors" OFF)
option(ROLYPOLY_BUILD_TESTS "Build the test suite" ON)
option(ROLYPOLY_BUILD_BENCH "Build the benchmarks" ON)
option(ROLYPOLY_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments the libraries)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Reproducible floating point: no fused multiply-add contraction (STYLE.md, Numerics).
add_compile_options(-ffp-contract=off -Wall -Wextra -Wno-psabi)
if(ROLYPOLY_WERROR)
  add_compile_options(-Werror)
endif()
if(ROLYPOLY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Everything comes from Debian's archive: no download at build time.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(FastFloat REQUIRED)

find_package(pugixml REQUIRED)
find_package(PkgConfig REQUIRED)
# libzip's CMake config in Debian needs its command-line tools; pkg-config does not.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
add_library(glpk::glpk UNKNOWN IMPORTED)
set_target_properties(glpk::glpk PROPERTIES IMPORTED_LOCATION ${GLPK_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${GLPK_INCLUDE_DIR})

# Where the CLI finds profiles/ when run from the build tree; installs use the share dir.
set(ROLYPOLY_SOURCE_PROFILES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/profiles")
set(ROLYPOLY_INSTALL_PROFILES_DIR "${CMAKE_INSTALL_PREFIX}/share/rolypoly/profiles")

add_subdirectory(printer)
add_subdirectory(src)

if(ROLYPOLY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

install(DIRECTORY profiles/ DESTINATION share/rolypoly/profiles)
