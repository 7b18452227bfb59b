# hdrvr_dicom: the only DCMTK user. Scanning, grouping, loading, the head phantom.
find_package(DCMTK REQUIRED CONFIG)
find_package(OpenJPEG REQUIRED CONFIG)  # JPEG 2000, which DCMTK's free codecs lack

add_library(hdrvr_dicom STATIC
  dicom_header.cpp
  uid.cpp
  stack_geometry.cpp
  dcmtk_io.cpp
  jpeg2000_decoder.cpp
  series_scanner.cpp
  volume_loader.cpp
  head_phantom.cpp
)
target_include_directories(hdrvr_dicom PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_dicom
  PUBLIC hdrvr::core Threads::Threads
  PRIVATE DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::oflog openjp2 hdrvr::warnings)
add_library(hdrvr::dicom ALIAS hdrvr_dicom)

# Fuzzing build (tests/dicom/CMakeLists.txt): instrument the library for libFuzzer coverage.
option(HDRVR_FUZZ "Build the libFuzzer target over DICOM parse-and-assemble (clang only)" OFF)
if(HDRVR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HDRVR_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
  endif()
  target_compile_options(hdrvr_dicom PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
