# One run of a scenario: the chain scenario -> mesh -> model -> options -> simulate, shared by
# the stages of pipelines/ and the calibrator's forward model (docs/architecture.md "Stages").
file(GLOB KOLSKY_RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
kolsky_add_module(run SOURCES ${KOLSKY_RUN_SOURCES} DEPENDS kolsky::data kolsky::solver)
