# hypre: Debian ships neither a CMake config nor a pkg-config file (headers in /usr/include/hypre).
# A CUDA-built hypre (scripts/build-hypre-cuda.sh) is preferred when HYPRE_ROOT points at it.
find_path(HYPRE_INCLUDE_DIR HYPRE.h HINTS ${HYPRE_ROOT}/include PATH_SUFFIXES hypre)
find_library(HYPRE_LIBRARY NAMES HYPRE HINTS ${HYPRE_ROOT}/lib)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(GeosphHypre REQUIRED_VARS HYPRE_LIBRARY HYPRE_INCLUDE_DIR)
set(HYPRE_FOUND ${GeosphHypre_FOUND})
if(HYPRE_FOUND AND NOT TARGET HYPRE::HYPRE)
  add_library(HYPRE::HYPRE UNKNOWN IMPORTED)
  set_target_properties(HYPRE::HYPRE PROPERTIES IMPORTED_LOCATION ${HYPRE_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${HYPRE_INCLUDE_DIR})
endif()
