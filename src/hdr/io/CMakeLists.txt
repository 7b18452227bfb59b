# hdrvr_hdr_io: the file formats around src/hdr — JSON profiles and calibration results
# (nlohmann-json, header-only), float EXR (OpenEXR), PNG (libpng) and a display's output files.
# Kept apart so the numeric targets link nothing but the standard library.
find_package(OpenEXR 3.1 REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
add_library(hdrvr_hdr_io STATIC
  profile_json.cpp
  image_io.cpp
  present_io.cpp
  calibration_json.cpp
)
target_link_libraries(hdrvr_hdr_io PUBLIC hdrvr::display hdrvr::calibration
  PRIVATE OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json hdrvr::warnings)
add_library(hdrvr::hdr_io ALIAS hdrvr_hdr_io)
