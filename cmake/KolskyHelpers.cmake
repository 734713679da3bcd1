# Warnings and sanitizers shared by every Kolsky target.
add_library(kolsky_warnings INTERFACE)
target_compile_options(kolsky_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor)
if(KOLSKY_SANITIZE)
  target_compile_options(kolsky_warnings INTERFACE -fsanitize=address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(kolsky_warnings INTERFACE -fsanitize=address,undefined)
endif()
add_library(kolsky::warnings ALIAS kolsky_warnings)

# kolsky_add_module(NAME SOURCES... DEPENDS targets...)
# One library per module: public headers in NAME/include, sources in NAME/src.
function(kolsky_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  if(NOT ARG_SOURCES)
    # A module whose sources do not exist yet: headers only.
    add_library(kolsky_${name} INTERFACE)
    add_library(kolsky::${name} ALIAS kolsky_${name})
    target_include_directories(kolsky_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(kolsky_${name} INTERFACE ${ARG_DEPENDS})
    return()
  endif()
  add_library(kolsky_${name} ${ARG_SOURCES})
  add_library(kolsky::${name} ALIAS kolsky_${name})
  target_include_directories(kolsky_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(kolsky_${name} PUBLIC ${ARG_DEPENDS} PRIVATE kolsky::warnings
                                                             ${ARG_PRIVATE_DEPENDS})
  set_target_properties(kolsky_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
