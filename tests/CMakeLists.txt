# One GoogleTest executable per module: tests/MODULE/*_test.cc -> kolsky_MODULE_tests.
include(GoogleTest)
function(kolsky_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  if(NOT sources OR NOT TARGET kolsky::${module})
    return()
  endif()
  add_executable(kolsky_${module}_tests ${sources})
  target_link_libraries(kolsky_${module}_tests PRIVATE kolsky::${module} kolsky_test_support
                                                       GTest::gtest_main GTest::gmock kolsky::warnings)
  if(module STREQUAL "solver")
    target_link_libraries(kolsky_solver_tests PRIVATE kolsky_solver_detail)
  endif()
  if(module STREQUAL "bar")
    target_link_libraries(kolsky_bar_tests PRIVATE kolsky::xlsxwriter)
  endif()
  target_compile_definitions(kolsky_${module}_tests PRIVATE
    KOLSKY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KOLSKY_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    KOLSKY_BINARY="$<TARGET_FILE:kolsky>")
  add_dependencies(kolsky_${module}_tests kolsky)
  gtest_discover_tests(kolsky_${module}_tests TEST_PREFIX "${module}." DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

file(GLOB KOLSKY_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cc)
add_library(kolsky_test_support STATIC ${KOLSKY_TEST_SUPPORT})
target_include_directories(kolsky_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(kolsky_test_support PUBLIC kolsky::data GTest::gtest PRIVATE kolsky::warnings)
target_compile_definitions(kolsky_test_support PUBLIC
  KOLSKY_SOURCE_DIR="${PROJECT_SOURCE_DIR}" KOLSKY_BINARY="$<TARGET_FILE:kolsky>")

foreach(module data bar solver run dic calibrate pipelines)
  kolsky_module_tests(${module})
endforeach()
