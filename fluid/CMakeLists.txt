# geosph::fluid — u–w–p pore water (issue: soil–water coupling). Empty until that lands.
add_library(geosph_fluid INTERFACE)
add_library(geosph::fluid ALIAS geosph_fluid)
target_link_libraries(geosph_fluid INTERFACE geosph::core)
