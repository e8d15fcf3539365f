# scanshade as a CMake library: add_subdirectory(scanshade) or FetchContent, then
#   target_link_libraries(app PRIVATE scanshade)
# Options are the target's, not the project's: set SCANSHADE_MAX_POLY_VERTS (default 32) to
# bound the clipper's stack on a small MCU. Inside Zephyr (zephyr/module.yml) the same sources
# become a Zephyr library. The Makefile remains the project's own build; this file is for users.
cmake_minimum_required(VERSION 3.13)
project(scanshade VERSION 0.5.0 LANGUAGES C)

set(SCANSHADE_MAX_POLY_VERTS 32 CACHE STRING "the most vertices a polygon may have (3..32)")

file(GLOB SCANSHADE_SOURCES ${CMAKE_CURRENT_LIST_DIR}/src/*.c)

if(ZEPHYR_BASE)
  zephyr_library_named(scanshade)
  zephyr_library_sources(${SCANSHADE_SOURCES})
  zephyr_include_directories(${CMAKE_CURRENT_LIST_DIR}/include)
  zephyr_compile_definitions(SHADE_MAX_POLY_VERTS=${SCANSHADE_MAX_POLY_VERTS})
  return()
endif()

add_library(scanshade STATIC ${SCANSHADE_SOURCES})
target_include_directories(scanshade PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
# PUBLIC: every file that includes scanshade/mesh.h must agree with the library on it
target_compile_definitions(scanshade PUBLIC SHADE_MAX_POLY_VERTS=${SCANSHADE_MAX_POLY_VERTS})
set_target_properties(scanshade PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
