# geosph::linalg — particle Poisson systems and their solvers (PETSc + hypre on the host, hypre on
# the device). Empty until the linalg issue lands; the dependencies are already found so that
# configure fails early when they are missing.
add_library(geosph_linalg INTERFACE)
add_library(geosph::linalg ALIAS geosph_linalg)
target_link_libraries(geosph_linalg INTERFACE geosph::core)
