cmake_minimum_required(VERSION 3.22)
project(hulk_robust VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # base_dir makes the cache hit from any checkout path (CI builds a fresh clone elsewhere).
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} ${CCACHE_PROGRAM})
endif()

# Fuzz build (clang, libFuzzer, ASan + UBSan): only the readers and their fuzz targets.
option(HULK_FUZZ "build the libFuzzer targets of tests/fuzz instead of the project (clang only)" OFF)
if(HULK_FUZZ)
  find_package(ZLIB REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CGAL 5.5 REQUIRED)  # OFF/OBJ/PLY go through CGAL's readers
  add_subdirectory(tests/fuzz)
  return()
endif()

# Sanitizer build of everything (CI runs the whole suite under it, .ci/run): ASan + UBSan, any
# finding aborts (halt_on_error is set in the tests' environment by .ci/run).
option(HULK_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(HULK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# CTest must come before CGAL: CGAL's CMake otherwise turns BUILD_TESTING off.
include(CTest)
find_package(CGAL 5.5 REQUIRED)
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB QUIET)
# Cairo draws the pictures (render, plot): PNG and SVG with text.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Exodus II (Debian libexodusii-dev, API 6.02): no CMake config or pkg-config file, so by hand.
find_path(EXODUS_INCLUDE_DIR exodusII.h)
find_library(EXODUS_LIBRARY NAMES exodus exoIIv2c)
find_library(NETCDF_LIBRARY NAMES netcdf)
if(NOT EXODUS_INCLUDE_DIR OR NOT EXODUS_LIBRARY OR NOT NETCDF_LIBRARY)
  message(FATAL_ERROR "Exodus II / netCDF not found (exodusII.h: ${EXODUS_INCLUDE_DIR}, "
          "library: ${EXODUS_LIBRARY}, netcdf: ${NETCDF_LIBRARY}); run tools/setup.sh "
          "(Debian packages libexodusii-dev libnetcdf-dev)")
endif()

# The library: everything but the command-line front ends.
# One folder per module under src/ (public headers under include/hulk/<module>/).
file(GLOB_RECURSE HULK_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
# Development aid for parallel work: -DHULK_DEV_FILTER=regex keeps only matching sources,
# commands, tests and benchmarks, so a half-written module elsewhere does not block a build.
set(HULK_DEV_FILTER "" CACHE STRING "regex of source names to build (development only)")
macro(hulk_filter var)
  if(HULK_DEV_FILTER)
    list(FILTER ${var} INCLUDE REGEX "${HULK_DEV_FILTER}")
  endif()
endmacro()
hulk_filter(HULK_SOURCES)
# The p4est/MPI backend is its own library (below): the serial library never depends on MPI.
list(FILTER HULK_SOURCES EXCLUDE REGEX "/src/p4est/")
set(HULK_RENDER_SOURCES ${HULK_SOURCES})
list(FILTER HULK_RENDER_SOURCES INCLUDE REGEX "/src/render/")
set_source_files_properties(${HULK_RENDER_SOURCES} PROPERTIES INCLUDE_DIRECTORIES "${CAIRO_INCLUDE_DIRS}")
# Kernel translation units: every sidedness and proximity decision of the mesher is made in
# these. `hulk` compiles them with the exact kernel; `hulk_fast` compiles them again with
# HULK_INEXACT (plain double predicates, rounded split vertices). All other sources are compiled
# once (hulk_common) and shared, so the two builds differ by rounding only.
set(HULK_KERNEL_REGEX "/src/(bsp/bsp_predicates|bsp/bsp_fragment|bsp/bsp_query|distance/distance)\\.cpp$")
set(HULK_KERNEL_SOURCES ${HULK_SOURCES})
list(FILTER HULK_KERNEL_SOURCES INCLUDE REGEX "${HULK_KERNEL_REGEX}")
set(HULK_COMMON_SOURCES ${HULK_SOURCES})
list(FILTER HULK_COMMON_SOURCES EXCLUDE REGEX "${HULK_KERNEL_REGEX}")
option(HULK_BUILD_FAST "also build hulk-fast: the same CLI with the inexact floating-point kernel" ON)

function(hulk_library_setup target)
  target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_link_libraries(${target} PUBLIC CGAL::CGAL Threads::Threads ZLIB::ZLIB nlohmann_json::nlohmann_json)
  # Only the render sources see Cairo's headers: the other objects keep their flags (and ccache hits).
  target_link_libraries(${target} PRIVATE ${CAIRO_LINK_LIBRARIES})
  # src/ for module-private headers shared across modules (src/common/).
  target_include_directories(${target} PRIVATE ${EXODUS_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_compile_definitions(${target} PUBLIC HULK_VERSION="${PROJECT_VERSION}")
endfunction()
add_library(hulk_common OBJECT ${HULK_COMMON_SOURCES})
hulk_library_setup(hulk_common)
add_library(hulk STATIC $<TARGET_OBJECTS:hulk_common> ${HULK_KERNEL_SOURCES})
hulk_library_setup(hulk)
target_link_libraries(hulk PRIVATE ${EXODUS_LIBRARY} ${NETCDF_LIBRARY})
if(HULK_BUILD_FAST)
  add_library(hulk_fast STATIC $<TARGET_OBJECTS:hulk_common> ${HULK_KERNEL_SOURCES})
  hulk_library_setup(hulk_fast)
  target_compile_definitions(hulk_fast PRIVATE HULK_INEXACT)
  target_link_libraries(hulk_fast PRIVATE ${EXODUS_LIBRARY} ${NETCDF_LIBRARY})
endif()

# The CLI: each tools/cmd_*.cpp registers one subcommand. Compiled once, linked twice.
file(GLOB HULK_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/cmd_*.cpp)
hulk_filter(HULK_CMD_SOURCES)
# mesh_cli (the mesh command's options and the work after the cycles) is shared with
# hulk-robust-mpi: one object, compiled once (CLI11 costs ~5 s CPU per translation unit).
add_library(hulk_mesh_cli OBJECT tools/mesh_cli.cpp)
target_link_libraries(hulk_mesh_cli PUBLIC hulk CLI11::CLI11)
target_compile_options(hulk_mesh_cli PRIVATE -Wall -Wextra)
add_library(hulk_cli_objects OBJECT tools/hulk-robust.cpp ${HULK_CMD_SOURCES})
target_link_libraries(hulk_cli_objects PUBLIC hulk CLI11::CLI11)
target_compile_options(hulk_cli_objects PRIVATE -Wall -Wextra)
add_executable(hulk-robust $<TARGET_OBJECTS:hulk_cli_objects> $<TARGET_OBJECTS:hulk_mesh_cli>)
target_link_libraries(hulk-robust PRIVATE hulk CLI11::CLI11)
if(HULK_BUILD_FAST)
  add_executable(hulk-fast $<TARGET_OBJECTS:hulk_cli_objects> $<TARGET_OBJECTS:hulk_mesh_cli>)
  target_link_libraries(hulk-fast PRIVATE hulk_fast CLI11::CLI11)
endif()

if(EXISTS ${CMAKE_SOURCE_DIR}/tools/hulk-gen.cpp)
  add_executable(hulk-gen tools/hulk-gen.cpp)
  target_link_libraries(hulk-gen PRIVATE hulk CLI11::CLI11)
  target_compile_options(hulk-gen PRIVATE -Wall -Wextra)
endif()

# The distributed mesher on p4est (Debian libp4est-dev, OpenMPI): hulk-robust-mpi.
option(HULK_P4EST "build hulk-robust-mpi (the mesher on p4est with MPI) when p4est and MPI are found" ON)
if(HULK_P4EST)
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only, no deprecated C++ bindings
  find_package(MPI COMPONENTS CXX)
  # libp4est-dev ships neither a CMake config nor a pkg-config file.
  find_path(P4EST_INCLUDE_DIR p8est.h)
  find_library(P4EST_LIBRARY NAMES p4est)
  find_library(SC_LIBRARY NAMES sc)
  if(MPI_CXX_FOUND AND P4EST_INCLUDE_DIR AND P4EST_LIBRARY AND SC_LIBRARY)
    file(GLOB HULK_P4EST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/p4est/*.cpp)
    add_library(hulk_p4est STATIC ${HULK_P4EST_SOURCES})
    target_include_directories(hulk_p4est PUBLIC ${P4EST_INCLUDE_DIR})
    target_link_libraries(hulk_p4est PUBLIC hulk MPI::MPI_CXX ${P4EST_LIBRARY} ${SC_LIBRARY})
    target_compile_options(hulk_p4est PRIVATE -Wall -Wextra)
    add_executable(hulk-robust-mpi tools/hulk-robust-mpi.cpp $<TARGET_OBJECTS:hulk_mesh_cli>)
    target_link_libraries(hulk-robust-mpi PRIVATE hulk_p4est CLI11::CLI11)
    target_compile_options(hulk-robust-mpi PRIVATE -Wall -Wextra)
    message(STATUS "p4est ${P4EST_LIBRARY} and MPI found: building hulk-robust-mpi")
  else()
    message(STATUS "p4est or MPI not found: no hulk-robust-mpi (tools/setup.sh installs them)")
    set(HULK_P4EST OFF)
  endif()
endif()

# Benchmarks: built with the tests (so they keep compiling), never run by ctest.
file(GLOB HULK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
hulk_filter(HULK_BENCH_SOURCES)
foreach(src ${HULK_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hulk CLI11::CLI11)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endforeach()

# Example programs for downstream libraries (each one builds only when its library is found).
option(HULK_EXAMPLES "build the example programs of examples/ (deal.II)" ON)
if(HULK_EXAMPLES)
  add_subdirectory(examples/dealii)
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
