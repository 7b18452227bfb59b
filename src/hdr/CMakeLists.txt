# hdrvr_hdr: photometry and perception (GSDF, PQ, colour, display profiles, display processors).
# The standard library only (STYLE.md §1); output_set.cpp adds the POSIX calls that make an output
# set atomic (every writer of files links it, the importer's phantom and the NRRD writer too).
add_library(hdrvr_hdr STATIC
  gsdf.cpp
  display_profile.cpp
  pq.cpp
  jnd_error.cpp
  dual_modulation.cpp
  tone_map.cpp
  test_images.cpp
  present.cpp
  measurements.cpp
  characteristic_curve.cpp
  conformance.cpp
  calibration.cpp
  plot.cpp
  conformance_plot.cpp
  pq_calibration.cpp
  backlight_psf_fit.cpp
  text_file.cpp
  utf8.cpp
  output_set.cpp
  screen_levels.cpp
  head_phantom_model.cpp
)
target_include_directories(hdrvr_hdr PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_hdr PUBLIC Threads::Threads PRIVATE hdrvr::warnings)
add_library(hdrvr::hdr ALIAS hdrvr_hdr)

# hdrvr_hdr_io: the file formats around it — JSON profiles (nlohmann-json, header-only), float EXR
# (OpenEXR) and PNG (libpng). Kept apart so the numeric core links nothing but the standard library.
find_package(OpenEXR 3.1 REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
add_library(hdrvr_hdr_io STATIC
  profile_json.cpp
  image_io.cpp
  present_io.cpp
  calibration_json.cpp
)
target_link_libraries(hdrvr_hdr_io PUBLIC hdrvr_hdr PRIVATE OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json hdrvr::warnings)
add_library(hdrvr::hdr_io ALIAS hdrvr_hdr_io)
