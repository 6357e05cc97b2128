# geosph::coupling — the time loop and the seepage-model interface. Empty until the coupling issue.
add_library(geosph_coupling INTERFACE)
add_library(geosph::coupling ALIAS geosph_coupling)
target_link_libraries(geosph_coupling INTERFACE geosph::solid geosph::fluid geosph::linalg)
