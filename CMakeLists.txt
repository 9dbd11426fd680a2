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

# Reproducible floating point: no fused multiply-add contraction (docs/style.md, "Numerics").
add_compile_options(-ffp-contract=off -Wall -Wextra -Wno-psabi)
if(ROLYPOLY_WERROR)
  add_compile_options(-Werror)
  # GCC 12 warns from inside libstdc++'s and fmt's headers once their code is inlined into ours
  # at -O3, about accesses that cannot happen: -Wrestrict on std::string's operator+ (GCC bug
  # 105329) and -Wstringop-overflow on fmt 9's fill_t (fmtlib/fmt#3334; GCC's meta-bug of bogus
  # -Wstringop-overflow warnings is 88443). They stay warnings; every other warning is an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
    add_compile_options(-Wno-error=restrict -Wno-error=stringop-overflow)
  endif()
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
# Clipper 6 (libpolyclipping-dev): polygon offsets and unions for the gluing jig.
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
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

# Installing (README "Installing"): the binary, its profiles and the slicer glue under one
# prefix. The CLI finds the profiles relative to its own place (../share/rolypoly/profiles),
# so the prefix may be any folder and may move.
install(DIRECTORY profiles/ DESTINATION share/rolypoly/profiles)
install(FILES slicer_plugin/cura/RolyPoly.py slicer_plugin/cura/README.md
        DESTINATION share/rolypoly/slicer_plugin/cura)
install(FILES slicer_plugin/prusaslicer/README.md
        DESTINATION share/rolypoly/slicer_plugin/prusaslicer)
install(FILES README.md examples/spot.stl DESTINATION share/doc/rolypoly)
# rolypoly.ini names the post-processing script by its absolute path: the installed copy names
# the binary where this install puts it (the prefix at install time, which is CPack's /usr for
# the Debian package).
install(CODE "
  file(READ \"${CMAKE_CURRENT_SOURCE_DIR}/slicer_plugin/prusaslicer/rolypoly.ini\" ini)
  string(REPLACE \"/usr/local/bin/rolypoly\" \"\${CMAKE_INSTALL_PREFIX}/bin/rolypoly\" ini \"\${ini}\")
  set(dest \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/share/rolypoly/slicer_plugin/prusaslicer\")
  file(MAKE_DIRECTORY \"\${dest}\")
  file(WRITE \"\${dest}/rolypoly.ini\" \"\${ini}\")
  message(STATUS \"Installing: \${dest}/rolypoly.ini\")
")

# cpack -G DEB: a Debian package with the binary, the profiles and the slicer plugins, its
# library dependencies found by dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME rolypoly)
set(CPACK_PACKAGE_VENDOR "rolypoly")
set(CPACK_PACKAGE_CONTACT "rolypoly maintainers <rolypoly@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "turn a closed mesh into a 3D-printable roly-poly toy that rights itself")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "prusa-slicer, cura-engine, cura")
include(CPack)
