# One-dimensional bar wave theory and gauge analysis: used by `kolsky pulses` and by the
# solver's simulated bars (DESIGN.md: one place for 1D bar theory).
file(GLOB KOLSKY_BAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
kolsky_add_module(bar SOURCES ${KOLSKY_BAR_SOURCES} DEPENDS kolsky::data Eigen3::Eigen
                  PRIVATE_DEPENDS OpenMP::OpenMP_CXX kolsky::freexl kolsky::libzip kolsky::expat)
