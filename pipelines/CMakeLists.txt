# The `kolsky` command. Each subcommand lives in its own src/cmd_*.cc and registers itself in
# src/main.cc. Only this module prints.
file(GLOB KOLSKY_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(REMOVE_ITEM KOLSKY_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cc)
kolsky_add_module(pipelines SOURCES ${KOLSKY_PIPELINE_SOURCES}
                  DEPENDS kolsky::data kolsky::bar kolsky::solver kolsky::dic CLI11::CLI11)
if(TARGET kolsky::calibrate)
  target_link_libraries(kolsky_pipelines PUBLIC kolsky::calibrate)
  target_compile_definitions(kolsky_pipelines PUBLIC KOLSKY_HAVE_CALIBRATE=1)
endif()
target_compile_definitions(kolsky_pipelines PRIVATE KOLSKY_VERSION="${PROJECT_VERSION}"
                           KOLSKY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(kolsky src/main.cc)
target_link_libraries(kolsky PRIVATE kolsky::pipelines kolsky::warnings)
target_compile_definitions(kolsky PRIVATE KOLSKY_VERSION="${PROJECT_VERSION}")
set_target_properties(kolsky PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
