# The printer host: its own library, knows nothing about meshes. Of src/ it uses only the
# result type (rolypoly_base); tests/printer/layering_test.cpp checks that it includes nothing
# else.
file(GLOB PRINTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(rolypoly_printer STATIC ${PRINTER_SOURCES})
target_include_directories(rolypoly_printer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rolypoly_printer PUBLIC rolypoly_base fmt::fmt
                      PRIVATE PkgConfig::SERIALPORT PkgConfig::LIBUSB nlohmann_json::nlohmann_json)
