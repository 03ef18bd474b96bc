# deal.II example: rebuilds a hulk-robust mesh (-o NAME.dealii) as a Triangulation<3> with
# hanging-node constraints and solves a Laplace test. Built only when deal.II 9.4 is found
# (Debian: libdeal.ii-dev, installed by tools/setup.sh). One translation unit (deal.II headers
# are heavy: about a minute to compile on this machine).
find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
if(NOT deal.II_FOUND)
  message(STATUS "deal.II 9.4 not found: examples/dealii (hulk_dealii_laplace) not built")
  return()
endif()
message(STATUS "deal.II ${DEAL_II_PACKAGE_VERSION} found: building hulk_dealii_laplace")
add_executable(hulk_dealii_laplace hulk_dealii_laplace.cpp)
# The language level deal.II 9.4 was built with (Debian: C++17), not the project's C++20.
set_target_properties(hulk_dealii_laplace PROPERTIES CXX_STANDARD 17)
# deal.II's compile flags, definitions, include paths and libraries (release or debug to match).
deal_ii_setup_target(hulk_dealii_laplace)
