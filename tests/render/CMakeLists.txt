hdrvr_add_test(render_tests
  SOURCES operators_test.cpp renderer_registry_test.cpp derived_fields_test.cpp transfer_function_test.cpp auto_tf_test.cpp cpu_raycaster_test.cpp
          stiff_cases_test.cpp camera_test.cpp mpr_test.cpp slice_measure_test.cpp
  LIBS hdrvr::render_cpu hdrvr::hdr_io LABELS unit)
hdrvr_add_test(render_io_tests
  SOURCES raw_volume_test.cpp preset_json_test.cpp preset_regression_test.cpp cpu_raycaster_paths_test.cpp
  LIBS hdrvr::render_io hdrvr::render_cpu hdrvr::hdr_io LABELS unit)
# The CLI end to end (hdrvr render, bench accuracy) on the real tooth volume, small images.
# Not in the sanitizer build, which builds no CLI (HDRVR_WITH_APP=OFF).
if(HDRVR_WITH_APP)
  find_package(nlohmann_json 3.10 REQUIRED CONFIG)
  hdrvr_add_test(render_cli_tests SOURCES render_cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
  add_dependencies(render_cli_tests hdrvr)
endif()
# The orientation matrix: phantom DICOM series in every orientation through the importer, reformatted
# (mpr) and rendered; the shared real heads.
hdrvr_add_test(mpr_phantom_tests SOURCES mpr_phantom_test.cpp LIBS hdrvr::dicom hdrvr::render_io hdrvr::render_cpu hdrvr::hdr_io LABELS unit)
