file(GLOB KOLSKY_DIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
# expat parses the setup XML of camera containers (SVF, CIHX).
kolsky_add_module(dic SOURCES ${KOLSKY_DIC_SOURCES}
                  DEPENDS kolsky::data Eigen3::Eigen kolsky::opencv OpenMP::OpenMP_CXX
                  PRIVATE_DEPENDS kolsky::expat)
