# geosph::solid — mixed TL/UL SPH solid (issue: solid module). Empty until that lands.
add_library(geosph_solid INTERFACE)
add_library(geosph::solid ALIAS geosph_solid)
target_link_libraries(geosph_solid INTERFACE geosph::core)
