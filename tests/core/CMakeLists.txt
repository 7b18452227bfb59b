# src/core: atomic output sets, progress and cancel, quantization, UTF-8.
hdrvr_add_test(core_tests SOURCES output_set_test.cpp progress_test.cpp quantize_test.cpp utf8_test.cpp
  LIBS hdrvr::core hdrvr::hdr_io LABELS unit)
