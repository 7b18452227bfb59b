# hdrvr — volume rendering for high-dynamic-range displays.
# C is enabled on purpose: Debian's VTK config references MPI::MPI_C (see ../shared/notes/toolchain.md §1).
cmake_minimum_required(VERSION 3.24)
project(hdrvr VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "DICOM-aware volume rendering for high-dynamic-range displays")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HDRVR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HDRVR_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# Quality-gate builds (setup.sh): sanitizers and libFuzzer targets need clang; they build the numeric
# core, the DICOM importer and the CPU renderer only (VTK, Qt and the CLI stay out).
option(HDRVR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HDRVR_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(HDRVR_WITH_VTK "Build the VTK GPU render path" ON)
option(HDRVR_WITH_QT "Build the Qt6 viewer" ON)
option(HDRVR_WITH_APP "Build the command-line tool" ON)
if(HDRVR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# One place for warnings; every hdrvr target links it.
add_library(hdrvr_warnings INTERFACE)
# -Wno-restrict: GCC 12's known false positive on std::string operator+ (GCC bug 105329).
target_compile_options(hdrvr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict> $<$<BOOL:${HDRVR_WARNINGS_AS_ERRORS}>:-Werror>)
add_library(hdrvr::warnings ALIAS hdrvr_warnings)

# Where the built-in display profiles and presets live at run time: the source tree for a build,
# /usr/share/hdrvr for an install. The executable looks beside itself first (see app/resources.cpp).
set(HDRVR_SOURCE_RESOURCES "${CMAKE_SOURCE_DIR}/resources")
set(HDRVR_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data")

find_package(Threads REQUIRED)

add_subdirectory(src/core)
add_subdirectory(src/hdr)
add_subdirectory(src/render)
add_subdirectory(src/dicom)
if(HDRVR_WITH_APP)
  add_subdirectory(src/app)
endif()

if(HDRVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HDRVR_WITH_APP)
  add_subdirectory(packaging)
endif()
