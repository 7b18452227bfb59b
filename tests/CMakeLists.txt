find_package(GTest REQUIRED)
include(GoogleTest)

# hdrvr_add_test(NAME SOURCES... LIBS ... [LABELS ...])
function(hdrvr_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main hdrvr::warnings)
  # Shared test helpers are included rooted at tests/ ("support/jnd_expect.h").
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    HDRVR_SHARED_DATA="${HDRVR_SHARED_DATA}"
    HDRVR_SOURCE_RESOURCES="${HDRVR_SOURCE_RESOURCES}"
    HDRVR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

add_subdirectory(core)
add_subdirectory(hdr)
add_subdirectory(render)
if(HDRVR_FUZZ)
  add_subdirectory(fuzz)
endif()
if(HDRVR_WITH_APP)
  add_subdirectory(app)
endif()
add_subdirectory(dicom)
if(TARGET hdrvr_render_vtk)
  add_subdirectory(render/vtk)  # label xserver: needs an X server (xvfb-run -a)
endif()

# Checks over the source tree (one definition per type name, third-party headers in their layer).
hdrvr_add_test(source_tree_tests SOURCES source_tree_test.cpp LABELS unit)
target_compile_definitions(source_tree_tests PRIVATE HDRVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
