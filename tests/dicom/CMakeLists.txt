find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(DCMTK REQUIRED CONFIG)
# The tests write their own broken files with DCMTK (malformed_test.cpp), so they link it too.
hdrvr_add_test(dicom_tests
  SOURCES series_scanner_test.cpp volume_loader_test.cpp dcmtk_io_test.cpp malformed_test.cpp head_phantom_test.cpp
          stack_geometry_test.cpp import_cli_test.cpp ../render/nrrd_test.cpp
  LIBS hdrvr::dicom hdrvr::nrrd DCMTK::dcmdata OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json
  LABELS unit data)
add_dependencies(dicom_tests hdrvr)  # import_cli_test runs the CLI
