find_package(nlohmann_json 3.10 REQUIRED CONFIG)
hdrvr_add_test(cli_tests SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(cli_tests hdrvr)
