file(GLOB KOLSKY_CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
if(KOLSKY_CALIBRATE_SOURCES)
  kolsky_add_module(calibrate SOURCES ${KOLSKY_CALIBRATE_SOURCES}
                    DEPENDS kolsky::data kolsky::solver kolsky::run kolsky::dic Ceres::ceres Eigen3::Eigen
                    PRIVATE_DEPENDS OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
endif()
