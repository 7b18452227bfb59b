# hdrvr_display: display profiles (immutable, validated; their measured characteristic curves) and
# what each kind of display makes of a luminance image — tone mapping, dual-modulation factorization,
# PQ and GSDF-calibrated drive levels, screen levels — with the forward model that says what it shows.
# A display kind is one file: every <kind>_processor.cpp here defines `const DisplayProcessor&
# <kind>Processor()` (dual_modulation_processor.cpp: dualModulationProcessor()), and the registry
# (display_processor.cpp) lists what this glob finds, in file-name order — no table to edit by hand.
file(GLOB kind_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_processor.cpp)
list(REMOVE_ITEM kind_sources display_processor.cpp)
list(SORT kind_sources)
set(kind_list "")
foreach(file ${kind_sources})
  string(REGEX REPLACE "\\.cpp$" "" stem ${file})
  string(REPLACE "_" ";" parts ${stem})
  set(function "")
  foreach(part ${parts})
    if(function STREQUAL "")
      set(function ${part})
    else()
      string(SUBSTRING ${part} 0 1 head)
      string(TOUPPER ${head} head)
      string(SUBSTRING ${part} 1 -1 tail)
      string(APPEND function ${head}${tail})
    endif()
  endforeach()
  string(APPEND kind_list "HDRVR_DISPLAY_PROCESSOR(${function})\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/display_processor_list.inc CONTENT "${kind_list}")

add_library(hdrvr_display STATIC
  measurements.cpp
  characteristic_curve.cpp
  display_profile.cpp
  tone_map.cpp
  dual_modulation.cpp
  present.cpp
  screen_levels.cpp
  test_images.cpp
  display_processor.cpp
  ${kind_sources}
)
target_include_directories(hdrvr_display PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hdrvr_display PUBLIC hdrvr::perception hdrvr::core PRIVATE hdrvr::warnings)
add_library(hdrvr::display ALIAS hdrvr_display)
