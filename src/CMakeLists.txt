# The library, one static target per topic, in layers (docs/architecture.md):
#
#   base      core/result.h (header-only: printer/ shares it)
#   core      core: numbers, I/O (atomic files, whole-file reads), rigid maps, hashes, progress
#   formats   mesh (readers, validation, repair, STL writer) and threemf (3MF read and write)
#   model     mass, print_model, layer_model, design, analysis
#   record    record: design.json
#   print     gcode, slicer, verify, postprocess
#   report    report
#   cli       the rolypoly executable (src/cli/)
#
# A target sees only the headers of its own topics and of what it links: each target gets an
# include folder of its own in the build tree with links to its public headers, and src/ is on
# no target's include path. An include against the layers therefore fails to build, and so does
# an include of a private header from another topic. Private headers (PRIVATE_HEADERS) are
# included by their own topic's files by name ("weld.h"), never as "mesh/weld.h".
# tests/layering/check_layers.cmake checks the same rules from the sources.

set(ROLYPOLY_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/include)

# rolypoly_library(NAME TOPICS t... [HEADERS h...] [PRIVATE_HEADERS h...] [DEPENDS ...]
#                  [PRIVATE_DEPENDS ...])
# HEADERS lists the public headers when a topic is shared between targets (core/result.h);
# otherwise every .h of the topics not in PRIVATE_HEADERS is public.
# rolypoly_header_links(ROOT TOPICS t... [HEADERS h...] [EXCLUDE h...]): the include folder
# ROOT with a link for every public header.
function(rolypoly_header_links root)
  cmake_parse_arguments(ARG "" "" "TOPICS;HEADERS;EXCLUDE" ${ARGN})
  file(REMOVE_RECURSE ${root})
  set(public_headers ${ARG_HEADERS})
  if(NOT ARG_HEADERS)
    foreach(topic ${ARG_TOPICS})
      file(GLOB_RECURSE topic_headers CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
           ${CMAKE_CURRENT_SOURCE_DIR}/${topic}/*.h)
      list(APPEND public_headers ${topic_headers})
    endforeach()
  endif()
  foreach(header ${ARG_EXCLUDE})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${header})
      message(FATAL_ERROR "${root}: ${header} is listed but does not exist")
    endif()
    list(REMOVE_ITEM public_headers ${header})
  endforeach()
  foreach(header ${public_headers})
    get_filename_component(folder ${root}/${header} DIRECTORY)
    file(MAKE_DIRECTORY ${folder})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${header} ${root}/${header} SYMBOLIC)
  endforeach()
endfunction()

function(rolypoly_library name)
  cmake_parse_arguments(ARG "" "" "TOPICS;HEADERS;EXCLUDE_HEADERS;PRIVATE_HEADERS;DEPENDS;PRIVATE_DEPENDS"
                        ${ARGN})
  set(include_root ${ROLYPOLY_INCLUDE_ROOT}/${name})
  rolypoly_header_links(${include_root} TOPICS ${ARG_TOPICS} HEADERS ${ARG_HEADERS}
                        EXCLUDE ${ARG_PRIVATE_HEADERS} ${ARG_EXCLUDE_HEADERS})
  # For tests/layering/check_layers.cmake: what this target holds and may include.
  string(CONCAT entry "set(layer_${name}_topics ${ARG_TOPICS})\n"
         "set(layer_${name}_depends ${ARG_DEPENDS})\n"
         "set(layer_${name}_private ${ARG_PRIVATE_HEADERS})\nlist(APPEND layers ${name})\n")
  set_property(GLOBAL APPEND_STRING PROPERTY ROLYPOLY_LAYERS "${entry}")
  set(sources)
  foreach(topic ${ARG_TOPICS})
    file(GLOB topic_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${topic}/*.cpp)
    list(APPEND sources ${topic_sources})
  endforeach()
  if(sources)
    add_library(${name} STATIC ${sources})
    set_property(GLOBAL APPEND PROPERTY ROLYPOLY_LIBRARY_TARGETS ${name})
    target_include_directories(${name} PUBLIC ${include_root})
    target_link_libraries(${name} PUBLIC ${ARG_DEPENDS} PRIVATE ${ARG_PRIVATE_DEPENDS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${include_root})
    target_link_libraries(${name} INTERFACE ${ARG_DEPENDS})
  endif()
endfunction()

# --- base and core ------------------------------------------------------------------------
rolypoly_library(rolypoly_base HEADERS core/result.h)
target_compile_definitions(rolypoly_base INTERFACE ROLYPOLY_VERSION="${PROJECT_VERSION}")

rolypoly_library(rolypoly_core TOPICS core
  EXCLUDE_HEADERS core/result.h
  PRIVATE_HEADERS core/unique_fd.h
  DEPENDS rolypoly_base Eigen3::Eigen fmt::fmt glpk::glpk)

# --- formats: meshes and 3MF --------------------------------------------------------------
rolypoly_library(rolypoly_mesh TOPICS mesh threemf
  PRIVATE_HEADERS mesh/clean_triangles.h mesh/hash_mix.h mesh/hole_fill.h mesh/orient.h
                  mesh/shell_union.h mesh/split_vertices.h mesh/topology.h mesh/weld.h
  DEPENDS rolypoly_core
  PRIVATE_DEPENDS CGAL::CGAL PkgConfig::LIBZIP pugixml::pugixml FastFloat::fast_float)

# --- model: mass properties, print profiles, the design and its analysis -------------------
rolypoly_library(rolypoly_mass TOPICS mass
  PRIVATE_HEADERS mass/surface_distance.h
  DEPENDS rolypoly_mesh
  PRIVATE_DEPENDS CGAL::CGAL)
rolypoly_library(rolypoly_print_model TOPICS print_model
  DEPENDS rolypoly_core
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
rolypoly_library(rolypoly_layer_model TOPICS layer_model
  PRIVATE_HEADERS layer_model/clipper_paths.h layer_model/polygon_moments.h
                  layer_model/layer_threads.h layer_model/shell_rules.h
                  layer_model/slice_mesh.h
  DEPENDS rolypoly_mass rolypoly_print_model
  PRIVATE_DEPENDS PkgConfig::POLYCLIPPING)
rolypoly_library(rolypoly_design TOPICS design
  DEPENDS rolypoly_mass rolypoly_print_model rolypoly_layer_model
  PRIVATE_DEPENDS PkgConfig::POLYCLIPPING)
rolypoly_library(rolypoly_analysis TOPICS analysis
  PRIVATE_HEADERS analysis/optimize_1d.h
  DEPENDS rolypoly_design
  PRIVATE_DEPENDS CGAL::CGAL)

# --- record: design.json -------------------------------------------------------------------
rolypoly_library(rolypoly_record TOPICS record
  PRIVATE_HEADERS record/json_node.h
  DEPENDS rolypoly_analysis nlohmann_json::nlohmann_json)

# --- print: G-code, slicers, verification, post-processing -----------------------------------
rolypoly_library(rolypoly_gcode TOPICS gcode
  DEPENDS rolypoly_mass
  PRIVATE_DEPENDS FastFloat::fast_float)
rolypoly_library(rolypoly_slicer TOPICS slicer
  DEPENDS rolypoly_record rolypoly_mesh)
rolypoly_library(rolypoly_verify TOPICS verify
  DEPENDS rolypoly_gcode rolypoly_record rolypoly_slicer)
rolypoly_library(rolypoly_postprocess TOPICS postprocess
  PRIVATE_HEADERS postprocess/sparse_moves.h postprocess/upper_cells.h
  DEPENDS rolypoly_verify)

# --- report -----------------------------------------------------------------------------------
rolypoly_library(rolypoly_report TOPICS report
  PRIVATE_HEADERS report/assets/view3d_js.h
  DEPENDS rolypoly_analysis)

get_property(layers GLOBAL PROPERTY ROLYPOLY_LAYERS)
file(WRITE ${CMAKE_BINARY_DIR}/layers.cmake "# Written by src/CMakeLists.txt\n${layers}")

# Everything above, for the tests, benchmarks and fuzz targets.
add_library(rolypoly_lib INTERFACE)
target_link_libraries(rolypoly_lib INTERFACE rolypoly_report rolypoly_postprocess rolypoly_slicer)

# --- the command-line tool --------------------------------------------------------------------
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(rolypoly ${CLI_SOURCES})
rolypoly_header_links(${ROLYPOLY_INCLUDE_ROOT}/rolypoly_cli TOPICS cli)
target_include_directories(rolypoly PRIVATE ${ROLYPOLY_INCLUDE_ROOT}/rolypoly_cli)
target_link_libraries(rolypoly PRIVATE rolypoly_report rolypoly_postprocess rolypoly_slicer
                      rolypoly_printer CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(rolypoly PRIVATE
  ROLYPOLY_SOURCE_PROFILES_DIR="${ROLYPOLY_SOURCE_PROFILES_DIR}"
  ROLYPOLY_INSTALL_PROFILES_DIR="${ROLYPOLY_INSTALL_PROFILES_DIR}")
install(TARGETS rolypoly RUNTIME DESTINATION bin)
