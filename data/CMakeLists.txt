file(GLOB KOLSKY_DATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
kolsky_add_module(data SOURCES ${KOLSKY_DATA_SOURCES}
                  DEPENDS Eigen3::Eigen kolsky::hdf5
                  PRIVATE_DEPENDS tomlplusplus::tomlplusplus)
