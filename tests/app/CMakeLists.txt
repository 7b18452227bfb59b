find_package(nlohmann_json 3.10 REQUIRED CONFIG)
hdrvr_add_test(cli_tests SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(cli_tests hdrvr)
# hdrvr slices on phantom series written for the purpose (src/dicom's writer).
hdrvr_add_test(slices_cli_tests SOURCES cmd_slices_test.cpp LIBS hdrvr::dicom nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(slices_cli_tests hdrvr)
find_path(HDRVR_DCMTK_DATA monitor.lut PATHS /usr/share/dcmtk /usr/local/share/dcmtk PATH_SUFFIXES dcmtk REQUIRED)
hdrvr_add_test(calibrate_cli_tests SOURCES cmd_calibrate_test.cpp LIBS hdrvr::hdr hdrvr::hdr_io nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(calibrate_cli_tests PRIVATE HDRVR_DCMTK_DATA="${HDRVR_DCMTK_DATA}")
add_dependencies(calibrate_cli_tests hdrvr)
if(HDRVR_WITH_QT)
  add_subdirectory(viewer)
endif()
hdrvr_add_test(progress_line_tests SOURCES progress_line_test.cpp LIBS hdrvr::app_progress LABELS unit)
# hdrvr under faults on real files (races, full and read-only file systems, links, signals, how soon a
# cancel ends a render): a bash script over the built executable. It mounts tmpfs file systems, so it
# needs root (CI is root) and fails, saying why, without it. Alone, so that the cancel timing is not
# measured beside other tests.
add_test(NAME fault_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh $<TARGET_FILE:hdrvr> ${HDRVR_SHARED_DATA})
set_tests_properties(fault_test PROPERTIES LABELS "cli;faults" RUN_SERIAL TRUE TIMEOUT 900)
# hdrvr measure on a phantom series written for the purpose.
hdrvr_add_test(measure_cli_tests SOURCES cmd_measure_test.cpp LIBS hdrvr::dicom nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(measure_cli_tests hdrvr)
# The volume resolver of the CLI and the viewer (src/app/sources) on real files.
find_package(OpenSSL REQUIRED)  # tests/support/dicom_files.h (TempDir beside its digests)
find_package(ZLIB REQUIRED)
hdrvr_add_test(sources_tests SOURCES sources/volume_source_test.cpp LIBS hdrvr::sources hdrvr::dicom hdrvr::render_io
  OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json LABELS unit)
# hdrvr render and bench accuracy end to end on the real tooth volume, small images.
hdrvr_add_test(render_cli_tests SOURCES cmd_render_test.cpp LIBS hdrvr::hdr_io hdrvr::perception nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(render_cli_tests hdrvr)
# hdrvr import: series listing, PHI only on request, NRRD and DICOM out, against dcm2niix's voxels.
hdrvr_add_test(import_cli_tests SOURCES cmd_import_test.cpp LIBS hdrvr::dicom hdrvr::render_io
  OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(import_cli_tests hdrvr)
# hdrvr bench accuracy, small: the analytic scenes and the CT head against its checked reference.
hdrvr_add_test(bench_accuracy_cli_tests SOURCES cmd_bench_accuracy_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(bench_accuracy_cli_tests hdrvr)
# hdrvr bench render's lossless search, small; its VTK peer needs an X server.
hdrvr_add_test(bench_render_cli_tests SOURCES cmd_bench_render_test.cpp LIBS nlohmann_json::nlohmann_json LABELS xserver)
add_dependencies(bench_render_cli_tests hdrvr)
# hdrvr presets list and render --tf NAME, with a user preset folder of the test's own.
hdrvr_add_test(presets_cli_tests SOURCES cmd_presets_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(presets_cli_tests hdrvr)
# hdrvr pacs against an Orthanc the test starts on free loopback ports (Debian's orthanc, a build
# dependency; without it the tests fail and say so).
find_program(HDRVR_ORTHANC Orthanc PATHS /usr/sbin /usr/bin)
find_file(HDRVR_ORTHANC_DICOMWEB libOrthancDicomWeb.so PATHS /usr/share/orthanc/plugins /usr/lib/orthanc NO_DEFAULT_PATH)
find_program(HDRVR_DCIODVFY dciodvfy)
find_package(DCMTK REQUIRED CONFIG)
hdrvr_add_test(pacs_cli_tests SOURCES cmd_pacs_test.cpp
  LIBS hdrvr::core hdrvr::hdr_io hdrvr::dicom_net DCMTK::dcmdata OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(pacs_cli_tests PRIVATE HDRVR_ORTHANC="${HDRVR_ORTHANC}" HDRVR_ORTHANC_DICOMWEB="${HDRVR_ORTHANC_DICOMWEB}"
  HDRVR_DCIODVFY="${HDRVR_DCIODVFY}")
add_dependencies(pacs_cli_tests hdrvr)
# hdrvr bench pacs, small: its own private Orthanc, against getscu/movescu (package dcmtk) and curl.
hdrvr_add_test(bench_pacs_cli_tests SOURCES cmd_bench_pacs_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(bench_pacs_cli_tests hdrvr)
