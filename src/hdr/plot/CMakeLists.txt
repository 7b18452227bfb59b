# hdrvr_plot: the one plotting module — axes, ticks and tick labels, axis titles with units, legend —
# that every chart hdrvr writes is drawn with (TF histograms, accuracy, conformance, benchmarks).
add_library(hdrvr_plot STATIC plot.cpp)
target_link_libraries(hdrvr_plot PUBLIC hdrvr::core PRIVATE hdrvr::warnings)
add_library(hdrvr::plot ALIAS hdrvr_plot)
