# hdrvr_dicom: the only DCMTK user (issue 3). Scanning, grouping, loading, the head phantom.
find_package(DCMTK REQUIRED CONFIG)
find_package(OpenJPEG REQUIRED CONFIG)  # JPEG 2000, which DCMTK's free codecs lack

add_library(hdrvr_dicom STATIC
  dicom_header.cpp
  stack_geometry.cpp
  dcmtk_io.cpp
  jpeg2000_decoder.cpp
  series_scanner.cpp
  volume_loader.cpp
  head_phantom.cpp
)
target_include_directories(hdrvr_dicom PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_dicom
  PUBLIC hdrvr::volume Threads::Threads
  PRIVATE DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::oflog openjp2 hdrvr::warnings)
add_library(hdrvr::dicom ALIAS hdrvr_dicom)
