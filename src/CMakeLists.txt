# The library, by topic; every topic folder's .cpp files belong to it. The CLI is a thin
# layer on top (src/cli/, one file per subcommand).
set(ROLYPOLY_TOPICS core mesh mass design print_model threemf slicer gcode report analysis verify
    postprocess)
set(ROLYPOLY_LIB_SOURCES)
foreach(topic ${ROLYPOLY_TOPICS})
  file(GLOB topic_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${topic}/*.cpp)
  list(APPEND ROLYPOLY_LIB_SOURCES ${topic_sources})
endforeach()

add_library(rolypoly_lib STATIC ${ROLYPOLY_LIB_SOURCES})
target_include_directories(rolypoly_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rolypoly_lib PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE CGAL::CGAL glpk::glpk PkgConfig::LIBZIP pugixml::pugixml FastFloat::fast_float)
target_compile_definitions(rolypoly_lib PUBLIC ROLYPOLY_VERSION="${PROJECT_VERSION}")

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(rolypoly ${CLI_SOURCES})
target_link_libraries(rolypoly PRIVATE rolypoly_lib rolypoly_printer CLI11::CLI11)
target_compile_definitions(rolypoly PRIVATE
  ROLYPOLY_SOURCE_PROFILES_DIR="${ROLYPOLY_SOURCE_PROFILES_DIR}"
  ROLYPOLY_INSTALL_PROFILES_DIR="${ROLYPOLY_INSTALL_PROFILES_DIR}")
install(TARGETS rolypoly RUNTIME DESTINATION bin)
