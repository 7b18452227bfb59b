# hdrvr_display: display profiles (immutable, validated; their measured characteristic curves) and
# what each kind of display makes of a luminance image — tone mapping, dual-modulation factorization,
# PQ and GSDF-calibrated drive levels, screen levels — with the forward model that says what it shows.
add_library(hdrvr_display STATIC
  measurements.cpp
  characteristic_curve.cpp
  display_profile.cpp
  tone_map.cpp
  dual_modulation.cpp
  present.cpp
  screen_levels.cpp
  test_images.cpp
  display_processor.cpp
  dual_modulation_processor.cpp
  pq_processor.cpp
  sdr_processor.cpp
)
target_link_libraries(hdrvr_display PUBLIC hdrvr::perception hdrvr::core PRIVATE hdrvr::warnings)
add_library(hdrvr::display ALIAS hdrvr_display)
