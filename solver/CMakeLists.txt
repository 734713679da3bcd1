file(GLOB KOLSKY_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
kolsky_add_module(solver SOURCES ${KOLSKY_SOLVER_SOURCES}
                  DEPENDS kolsky::data kolsky::bar Eigen3::Eigen OpenMP::OpenMP_CXX
                  PRIVATE_DEPENDS kolsky::gmsh)
# The solver's internal headers (kolsky::solver::detail), for its unit tests only
# (tests/support/solver_detail.h); not part of the public API.
add_library(kolsky_solver_detail INTERFACE)
target_include_directories(kolsky_solver_detail INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(kolsky_solver_detail INTERFACE kolsky::solver)
