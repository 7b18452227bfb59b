# src/render: the operator table, the renderer registry, fields, TFs, cameras, MPR and measurements.
hdrvr_add_test(render_tests
  SOURCES operators_test.cpp renderer_registry_test.cpp derived_fields_test.cpp transfer_function_test.cpp auto_tf_test.cpp
          camera_test.cpp cuts_test.cpp mpr_test.cpp slice_measure_test.cpp
  LIBS hdrvr::render_cpu hdrvr::render_io hdrvr::hdr_io LABELS unit)
# The orientation matrix: phantom DICOM series in every orientation through the importer, reformatted
# (mpr) and rendered; the shared real heads.
hdrvr_add_test(mpr_phantom_tests SOURCES mpr_phantom_test.cpp LIBS hdrvr::dicom hdrvr::render_io hdrvr::render_cpu hdrvr::hdr_io LABELS unit)
add_subdirectory(cpu)
add_subdirectory(io)
