# hdrvr_dicom: the only DCMTK user (issue 3).
