# Every dependency is a Debian 12 package; scripts/install-deps.sh installs them.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)

# OpenCV: Debian's libopencv-dev meta package ships the CMake config but drags in every
# contrib module (VTK, Qt, ...). We install only core, imgproc and imgcodecs and find them here.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND)
  add_library(kolsky_opencv INTERFACE)
  target_include_directories(kolsky_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(kolsky_opencv INTERFACE ${OpenCV_LIBS})
else()
  find_path(KOLSKY_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  find_library(KOLSKY_OPENCV_CORE opencv_core REQUIRED)
  find_library(KOLSKY_OPENCV_IMGPROC opencv_imgproc REQUIRED)
  find_library(KOLSKY_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
  add_library(kolsky_opencv INTERFACE)
  target_include_directories(kolsky_opencv SYSTEM INTERFACE ${KOLSKY_OPENCV_INCLUDE_DIR})
  target_link_libraries(kolsky_opencv INTERFACE ${KOLSKY_OPENCV_IMGCODECS}
                                                ${KOLSKY_OPENCV_IMGPROC} ${KOLSKY_OPENCV_CORE})
  message(STATUS "OpenCV (core, imgproc, imgcodecs): ${KOLSKY_OPENCV_CORE}")
endif()
add_library(kolsky::opencv ALIAS kolsky_opencv)

# gmsh: libgmsh-dev ships gmsh.h and libgmsh.so but no CMake config.
find_path(KOLSKY_GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(KOLSKY_GMSH_LIBRARY gmsh REQUIRED)
add_library(kolsky_gmsh INTERFACE)
target_include_directories(kolsky_gmsh SYSTEM INTERFACE ${KOLSKY_GMSH_INCLUDE_DIR})
target_link_libraries(kolsky_gmsh INTERFACE ${KOLSKY_GMSH_LIBRARY})
add_library(kolsky::gmsh ALIAS kolsky_gmsh)
message(STATUS "gmsh: ${KOLSKY_GMSH_LIBRARY}")

# cpp-httplib (libcpp-httplib-dev): the loopback page of `kolsky roi`. Debian builds it as a
# shared library with the header; it ships a pkg-config file but no CMake config.
find_path(KOLSKY_HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
find_library(KOLSKY_HTTPLIB_LIBRARY cpp-httplib REQUIRED)
add_library(kolsky_httplib INTERFACE)
target_include_directories(kolsky_httplib SYSTEM INTERFACE ${KOLSKY_HTTPLIB_INCLUDE_DIR})
target_link_libraries(kolsky_httplib INTERFACE ${KOLSKY_HTTPLIB_LIBRARY})
add_library(kolsky::httplib ALIAS kolsky_httplib)

add_library(kolsky_hdf5 INTERFACE)
target_include_directories(kolsky_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(kolsky_hdf5 INTERFACE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(kolsky_hdf5 INTERFACE ${HDF5_DEFINITIONS})
add_library(kolsky::hdf5 ALIAS kolsky_hdf5)

if(KOLSKY_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(KOLSKY_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Spreadsheets for gauge records (bar/worksheet.h): libfreexl (.xls), libzip and expat (.xlsx),
# through pkg-config; libxlsxwriter only writes the test workbooks.
find_package(PkgConfig REQUIRED)
pkg_check_modules(KOLSKY_FREEXL REQUIRED IMPORTED_TARGET GLOBAL freexl)
pkg_check_modules(KOLSKY_LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
pkg_check_modules(KOLSKY_EXPAT REQUIRED IMPORTED_TARGET GLOBAL expat)
add_library(kolsky::freexl ALIAS PkgConfig::KOLSKY_FREEXL)
add_library(kolsky::libzip ALIAS PkgConfig::KOLSKY_LIBZIP)
add_library(kolsky::expat ALIAS PkgConfig::KOLSKY_EXPAT)
if(KOLSKY_BUILD_TESTS OR KOLSKY_BUILD_BENCHMARKS)
  pkg_check_modules(KOLSKY_XLSXWRITER REQUIRED IMPORTED_TARGET GLOBAL xlsxwriter)
  add_library(kolsky::xlsxwriter ALIAS PkgConfig::KOLSKY_XLSXWRITER)
endif()
