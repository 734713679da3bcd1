# Google Benchmark targets: benchmarks/NAME_benchmark.cc -> kolsky_NAME_benchmark.
# Figures go to docs/performance.md with the command and the machine.
file(GLOB KOLSKY_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(source ${KOLSKY_BENCHMARKS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(kolsky_${name} ${source})
  target_link_libraries(kolsky_${name} PRIVATE kolsky::pipelines benchmark::benchmark kolsky::warnings)
  target_compile_definitions(kolsky_${name} PRIVATE KOLSKY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(kolsky_workbook_benchmark PRIVATE kolsky::xlsxwriter)
# The calibration twins' scene and measurements, shared with the tests (header-only).
target_include_directories(kolsky_calibrate_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
