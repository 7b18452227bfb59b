hdrvr_add_test(display_tests SOURCES display_profile_test.cpp dual_modulation_test.cpp present_test.cpp screen_levels_test.cpp
  LIBS hdrvr::display hdrvr::hdr_io nlohmann_json::nlohmann_json OpenEXR::OpenEXR LABELS unit)
