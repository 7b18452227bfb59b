# The GSDF against DCMTK's own implementation (dcmimgle), PQ, the JND comparator.
hdrvr_add_test(perception_tests SOURCES gsdf_test.cpp pq_test.cpp jnd_error_test.cpp
  LIBS hdrvr::perception hdrvr::hdr_io DCMTK::dcmimgle LABELS unit)
