file(GLOB KOLSKY_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
kolsky_add_module(solver SOURCES ${KOLSKY_SOLVER_SOURCES}
                  DEPENDS kolsky::data kolsky::bar Eigen3::Eigen OpenMP::OpenMP_CXX
                  PRIVATE_DEPENDS kolsky::gmsh)
