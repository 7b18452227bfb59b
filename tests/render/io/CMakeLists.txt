# NRRD, the raw classic volumes, TF presets and saved scenes.
hdrvr_add_test(render_io_tests
  SOURCES nrrd_test.cpp raw_volume_test.cpp preset_json_test.cpp preset_json_regression_test.cpp scene_json_test.cpp
  LIBS hdrvr::render_io hdrvr::render_cpu hdrvr::hdr_io LABELS unit)
