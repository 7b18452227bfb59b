# hdrvr_render_io: the file formats around the renderer — NRRD volumes (read and written), the raw
# classic volumes (zlib for .gz), TF presets / tf.json and saved scenes (nlohmann-json). Kept apart so the numeric
# core links only the standard library.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
add_library(hdrvr_render_io STATIC
  nrrd.cpp
  raw_volume.cpp
  preset_json.cpp
  scene_json.cpp
)
target_link_libraries(hdrvr_render_io PUBLIC hdrvr::render PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json hdrvr::warnings)
add_library(hdrvr::render_io ALIAS hdrvr_render_io)
