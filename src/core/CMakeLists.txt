# hdrvr_core: the vocabulary every layer speaks — units, images, volumes, errors, progress and
# cancel, parallel loops, number formatting, text and UTF-8, atomic output sets — and the built-in
# head phantom's HU model (the DICOM writer and the renderers' test volumes share it). Its own folder
# beside hdr, dicom and render (not inside hdr) because src/dicom and src/render both use it as
# siblings and neither may include the other: a volume is not photometry. The standard library and
# the POSIX calls that make an output set atomic only.
add_library(hdrvr_core STATIC
  text_file.cpp
  utf8.cpp
  output_set.cpp
  head_phantom_model.cpp
)
target_include_directories(hdrvr_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_core PUBLIC Threads::Threads PRIVATE hdrvr::warnings)
add_library(hdrvr::core ALIAS hdrvr_core)
