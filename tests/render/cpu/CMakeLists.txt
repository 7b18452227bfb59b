# The CPU reference renderer: closed forms, its fast paths against the plain march, stiff inputs.
hdrvr_add_test(render_cpu_tests
  SOURCES cpu_raycaster_test.cpp cpu_raycaster_paths_test.cpp cpu_raycaster_stiff_cases_test.cpp cpu_raycaster_cuts_test.cpp
          cpu_raycaster_cubic_test.cpp
  LIBS hdrvr::render_cpu hdrvr::render_io hdrvr::hdr_io LABELS unit)
