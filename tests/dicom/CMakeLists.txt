find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(DCMTK REQUIRED CONFIG)
# The tests write their own broken files with DCMTK (volume_loader_malformed_test.cpp), so they link it too.
hdrvr_add_test(dicom_tests
  SOURCES series_scanner_test.cpp volume_loader_test.cpp dcmtk_io_test.cpp volume_loader_malformed_test.cpp head_phantom_test.cpp
          stack_geometry_test.cpp uid_test.cpp secondary_capture_test.cpp
  LIBS hdrvr::dicom hdrvr::render DCMTK::dcmdata OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json
  LABELS unit)
# What hdrvr writes is checked by an independent validator, dicom3tools (a build dependency): when it
# is missing the conformance test fails and says so, it does not skip.
find_program(HDRVR_DCIODVFY dciodvfy)
find_program(HDRVR_DCENTVFY dcentvfy)
target_compile_definitions(dicom_tests PRIVATE HDRVR_DCIODVFY="${HDRVR_DCIODVFY}" HDRVR_DCENTVFY="${HDRVR_DCENTVFY}")

# The PACS side against a real archive: Debian's Orthanc (a build dependency), started by the tests
# on free loopback ports. When it is missing the tests fail and say so; they do not skip.
find_program(HDRVR_ORTHANC Orthanc PATHS /usr/sbin /usr/bin)
find_file(HDRVR_ORTHANC_DICOMWEB libOrthancDicomWeb.so PATHS /usr/share/orthanc/plugins /usr/lib/orthanc NO_DEFAULT_PATH)
hdrvr_add_test(dicom_net_tests
  SOURCES net/pacs_config_test.cpp net/dimse_client_test.cpp net/dicomweb_client_test.cpp net/study_cache_test.cpp
  LIBS hdrvr::dicom_net hdrvr::dicom DCMTK::dcmdata OpenSSL::SSL OpenSSL::Crypto ZLIB::ZLIB nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(dicom_net_tests PRIVATE HDRVR_ORTHANC="${HDRVR_ORTHANC}" HDRVR_ORTHANC_DICOMWEB="${HDRVR_ORTHANC_DICOMWEB}")

# Fuzzing (optional, clang only): configure a separate build with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DHDRVR_FUZZ=ON && ninja -C build-fuzz dicom_fuzz
#   ctest --test-dir build-fuzz -L fuzz
# The fuzz test runs for a bounded 20 s and is never part of the default test run. malloc_limit is
# raised because DCMTK allocates (without touching) the value size a header claims before it finds
# the file too short; that costs address space, not memory, and is not a finding.
if(HDRVR_FUZZ)
  add_executable(dicom_fuzz fuzz/dicom_fuzz.cpp)
  target_link_libraries(dicom_fuzz PRIVATE hdrvr::dicom hdrvr::warnings)
  target_compile_options(dicom_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(dicom_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  set(corpus ${CMAKE_BINARY_DIR}/fuzz_corpus)
  file(MAKE_DIRECTORY ${corpus})
  add_test(NAME dicom_fuzz
    COMMAND dicom_fuzz -max_total_time=${HDRVR_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=16384 -max_len=65536
            ${corpus} ${HDRVR_SHARED_DATA}/pydicom_transfer_syntax_singles)
  set_tests_properties(dicom_fuzz PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
