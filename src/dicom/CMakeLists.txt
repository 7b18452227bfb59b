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
  dicom_file_writer.cpp
  secondary_capture.cpp
)
target_include_directories(hdrvr_dicom PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_dicom
  PUBLIC hdrvr::core Threads::Threads
  PRIVATE DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::oflog openjp2 hdrvr::warnings)
add_library(hdrvr::dicom ALIAS hdrvr_dicom)

# hdrvr_dicom_net: the PACS side (site configuration, DIMSE through DCMTK's dcmnet, DICOMweb through
# libcurl), apart so that what only reads files does not link the network. The .deb's runtime
# dependency on libcurl4 follows from the binary (CPACK_DEBIAN_PACKAGE_SHLIBDEPS).
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CURL REQUIRED)
add_library(hdrvr_dicom_net STATIC net/pacs_config.cpp net/instance_folder.cpp net/dimse_client.cpp net/dicomweb_client.cpp
  net/private_archive.cpp net/study_cache.cpp net/archive_client.cpp)
target_include_directories(hdrvr_dicom_net PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_dicom_net
  PUBLIC hdrvr::core hdrvr::dicom
  PRIVATE DCMTK::dcmnet DCMTK::dcmtls DCMTK::dcmdata DCMTK::oflog CURL::libcurl nlohmann_json::nlohmann_json Threads::Threads hdrvr::warnings)
add_library(hdrvr::dicom_net ALIAS hdrvr_dicom_net)

# Fuzzing build (tests/dicom/CMakeLists.txt): instrument the library for libFuzzer coverage.
option(HDRVR_FUZZ "Build the libFuzzer target over DICOM parse-and-assemble (clang only)" OFF)
if(HDRVR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HDRVR_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
  endif()
  target_compile_options(hdrvr_dicom PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
