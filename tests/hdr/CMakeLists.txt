# src/hdr, folder by folder.
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(DCMTK REQUIRED CONFIG)
find_package(OpenEXR 3.1 REQUIRED CONFIG)
add_subdirectory(perception)
add_subdirectory(display)
add_subdirectory(plot)
add_subdirectory(calibration)
add_subdirectory(io)
