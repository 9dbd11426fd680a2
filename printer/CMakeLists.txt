# The printer host: its own library, knows nothing about meshes.
file(GLOB PRINTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(rolypoly_printer STATIC ${PRINTER_SOURCES})
target_include_directories(rolypoly_printer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rolypoly_printer PUBLIC fmt::fmt
                      PRIVATE PkgConfig::SERIALPORT PkgConfig::LIBUSB nlohmann_json::nlohmann_json)
