# omniform — vision-based formation control runtime (Das et al., IEEE T-RA 2002).
cmake_minimum_required(VERSION 3.22)
project(omniform VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(OMNIFORM_WERROR "Treat warnings as errors" ON)
option(OMNIFORM_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OMNIFORM_TSAN "Build with ThreadSanitizer" OFF)
if(OMNIFORM_ASAN AND OMNIFORM_TSAN)
  message(FATAL_ERROR "OMNIFORM_ASAN and OMNIFORM_TSAN cannot be combined")
endif()

# Warnings for our own code only; third-party headers come in as SYSTEM includes.
set(OMNIFORM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
if(OMNIFORM_WERROR)
  list(APPEND OMNIFORM_WARNINGS -Werror)
endif()
if(OMNIFORM_ASAN OR OMNIFORM_TSAN)
  # GCC 12 reports maybe-uninitialized inside libstdc++'s <regex> and
  # <functional> when sanitizers instrument optimized code: false positives
  # in headers that are not ours.
  list(APPEND OMNIFORM_WARNINGS -Wno-maybe-uninitialized)
endif()

if(OMNIFORM_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OMNIFORM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui ccalib)
find_package(box2d 2.4 REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(OmniformTargets)
include(OmniformLcm)

enable_testing()

# Every folder; a developer may build a subset while others are mid-edit
# (-DOMNIFORM_AREAS="messages;agents"). Empty — the default — means all, so
# that a build directory picks up folders added later.
set(OMNIFORM_ALL_AREAS messages agents hybrid config controllers safety formation estimators vision sim nodes report
  bridge replay)
set(OMNIFORM_AREAS "" CACHE STRING "Library folders under src/ to build (empty: all)")
if(OMNIFORM_AREAS)
  set(OMNIFORM_BUILD_AREAS ${OMNIFORM_AREAS})
else()
  set(OMNIFORM_BUILD_AREAS ${OMNIFORM_ALL_AREAS})
endif()
foreach(area ${OMNIFORM_BUILD_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()
add_subdirectory(tools)
add_subdirectory(tests)
