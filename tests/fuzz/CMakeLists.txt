# libFuzzer targets over every reader of untrusted input (configure with -DHULK_FUZZ=ON and
# CMAKE_CXX_COMPILER=clang++-14; tests/fuzz/run_fuzz.py does both). Only the reader sources are
# compiled, with ASan + UBSan, so a fuzz build takes a minute instead of the whole library.
set(HULK_FUZZ_SOURCES
  ${CMAKE_SOURCE_DIR}/src/common/atomic_file.cpp
  ${CMAKE_SOURCE_DIR}/src/common/read_file.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/stl.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/surface_io.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/polygon_files.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/off.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/gocad_tsurf.cpp
  ${CMAKE_SOURCE_DIR}/src/surface_io/gocad_model.cpp
  ${CMAKE_SOURCE_DIR}/src/soup/soup.cpp
  ${CMAKE_SOURCE_DIR}/src/io/read_mesh.cpp
  ${CMAKE_SOURCE_DIR}/src/io/read_mesh_vtu.cpp
  ${CMAKE_SOURCE_DIR}/src/io/read_mesh_vtk.cpp
  ${CMAKE_SOURCE_DIR}/src/io/read_points.cpp
  ${CMAKE_SOURCE_DIR}/src/model/solid_spec.cpp
  ${CMAKE_SOURCE_DIR}/src/model/model_source.cpp)
set(HULK_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -g -O1 -Wall -Wextra)
add_library(hulk_fuzz_readers STATIC ${HULK_FUZZ_SOURCES})
target_include_directories(hulk_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(hulk_fuzz_readers PUBLIC ZLIB::ZLIB nlohmann_json::nlohmann_json CGAL::CGAL)
target_compile_options(hulk_fuzz_readers PUBLIC ${HULK_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
file(GLOB HULK_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${HULK_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hulk_fuzz_readers)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
