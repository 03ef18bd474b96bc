find_package(Catch2 2 REQUIRED)
include(Catch)

# One executable per test_*.cpp so a slow CGAL-heavy test file does not rebuild the rest.
file(GLOB HULK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
hulk_filter(HULK_TEST_SOURCES)
foreach(src ${HULK_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hulk Catch2::Catch2WithMain)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    HULK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HULK_BINARY_DIR="${CMAKE_BINARY_DIR}"
    HULK_CLI="$<TARGET_FILE:hulk-robust>")
  add_dependencies(${name} hulk-robust)
  if(TARGET hulk-gen)
    add_dependencies(${name} hulk-gen)
    target_compile_definitions(${name} PRIVATE HULK_GEN="$<TARGET_FILE:hulk-gen>")
  endif()
  if(TARGET hulk-fast)
    add_dependencies(${name} hulk-fast)
    target_compile_definitions(${name} PRIVATE HULK_FAST_CLI="$<TARGET_FILE:hulk-fast>")
  endif()
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} PROPERTIES TIMEOUT 300)
endforeach()

# End-to-end checks with an independent reader (python3-meshio etc.), run by /usr/bin/python3.
file(GLOB HULK_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e_*.py)
hulk_filter(HULK_PY_TESTS)
foreach(py ${HULK_PY_TESTS})
  get_filename_component(name ${py} NAME_WE)
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${py}
           --cli $<TARGET_FILE:hulk-robust> --source ${CMAKE_SOURCE_DIR} --work ${CMAKE_BINARY_DIR}/e2e/${name})
  # Exit code 77: the script skipped itself (a tool it needs was not built or installed).
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  set(env "")
  # The inexact-kernel build of the same CLI (HULK_BUILD_FAST), for scripts that compare the two.
  if(TARGET hulk-fast)
    list(APPEND env "HULK_FAST_CLI=$<TARGET_FILE:hulk-fast>")
  endif()
  # The deal.II example (examples/dealii, built when deal.II 9.4 is found).
  if(TARGET hulk_dealii_laplace)
    list(APPEND env "HULK_DEALII_LAPLACE=$<TARGET_FILE:hulk_dealii_laplace>")
  endif()
  # The MPI mesher (HULK_P4EST) and the mpirun found with it, for e2e_mpi.py.
  if(TARGET hulk-robust-mpi)
    list(APPEND env "HULK_MPI_CLI=$<TARGET_FILE:hulk-robust-mpi>" "HULK_MPIEXEC=${MPIEXEC_EXECUTABLE}")
  endif()
  if(env)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}")
  endif()
endforeach()
# 44 mpirun launches with up to 4 ranks on 2 cores: longer than the other scripts.
if(TEST e2e_mpi)
  # COST: started first, so a -j2 run overlaps it with the rest of the suite.
  set_tests_properties(e2e_mpi PROPERTIES TIMEOUT 600 COST 1000)
endif()
