# The installed package (docs/api/package.md): the module libraries and their public headers, the
# CMake package GeoSPH (find_package(GeoSPH), targets GeoSPH::core, ::solid, ::fluid, ::linalg,
# ::coupling) and the pkg-config file geosph.pc. Included by the top-level CMakeLists.txt after
# the modules; the in-tree names (geosph::core, ...) stay as they are.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GEOSPH_MODULES core parallel solid fluid linalg coupling scene)
set(GEOSPH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/GeoSPH)

# Every module says $<BUILD_INTERFACE:...> $<INSTALL_INTERFACE:include> for its include folder:
# an installed target must not carry folders of the source or build tree.

set(_geosph_export_targets geosph_options)
set_target_properties(geosph_options PROPERTIES EXPORT_NAME options)  # internal: GEOSPH_REAL_FLOAT, ...
foreach(_m ${GEOSPH_MODULES})
  set(_t geosph_${_m})
  list(APPEND _geosph_export_targets ${_t})
  set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_m})
  get_target_property(_type ${_t} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    # 0.x: no ABI promise between minor versions (used only for shared libraries).
    set_target_properties(${_t} PROPERTIES VERSION ${PROJECT_VERSION}
                          SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  endif()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_m}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "*.cuh")
endforeach()

install(TARGETS ${_geosph_export_targets} EXPORT GeoSPHTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT GeoSPHTargets NAMESPACE GeoSPH:: FILE GeoSPHTargets.cmake
        DESTINATION ${GEOSPH_INSTALL_CMAKEDIR})

# ---- GeoSPHConfig.cmake / GeoSPHConfigVersion.cmake -------------------------------------------
if(BUILD_SHARED_LIBS)
  set(GEOSPH_SHARED_LIBS ON)
else()
  set(GEOSPH_SHARED_LIBS OFF)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/GeoSPHConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/GeoSPHConfig.cmake
                              INSTALL_DESTINATION ${GEOSPH_INSTALL_CMAKEDIR})
# While the major version is 0, a minor version may break the API: 0.1.x only satisfies 0.1.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_geosph_compat SameMinorVersion)
else()
  set(_geosph_compat SameMajorVersion)
endif()
write_basic_package_version_file(${PROJECT_BINARY_DIR}/GeoSPHConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY ${_geosph_compat})
set(_geosph_config_files ${PROJECT_BINARY_DIR}/GeoSPHConfig.cmake
                         ${PROJECT_BINARY_DIR}/GeoSPHConfigVersion.cmake)
if(GEOSPH_HAVE_HYPRE)
  list(APPEND _geosph_config_files ${PROJECT_SOURCE_DIR}/cmake/FindGeosphHypre.cmake)
endif()
install(FILES ${_geosph_config_files} DESTINATION ${GEOSPH_INSTALL_CMAKEDIR})

# ---- geosph.pc ---------------------------------------------------------------------------------
# Relocatable (prefix from the .pc file's own folder), so that `cmake --install --prefix` works.
file(RELATIVE_PATH _geosph_pc_to_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" _geosph_pc_to_prefix "${_geosph_pc_to_prefix}")
set(GEOSPH_PC_PREFIX "\${pcfiledir}/${_geosph_pc_to_prefix}")
set(GEOSPH_PC_LIBS "")
foreach(_m scene coupling fluid solid linalg core)  # link order: users before what they use
  get_target_property(_type geosph_${_m} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    string(APPEND GEOSPH_PC_LIBS " -lgeosph_${_m}")
  endif()
endforeach()
# Public: Eigen and fmt (by their pkg-config names), OpenMP (flags), the build's definitions.
set(GEOSPH_PC_REQUIRES "eigen3 fmt")
set(GEOSPH_PC_CFLAGS "${OpenMP_CXX_FLAGS}")
set(GEOSPH_PC_LIBS_PUBLIC "${OpenMP_CXX_FLAGS}")
if(GEOSPH_DEPS_PREFIX)  # header-only Eigen and fmt from the vendored prefix, no .pc files there
  set(GEOSPH_PC_REQUIRES "")
  string(APPEND GEOSPH_PC_CFLAGS " -I${GEOSPH_DEPS_PREFIX}/include/eigen3 -I${GEOSPH_DEPS_PREFIX}/include -DFMT_HEADER_ONLY=1")
endif()
if(GEOSPH_REAL STREQUAL "float")
  string(APPEND GEOSPH_PC_CFLAGS " -DGEOSPH_REAL_FLOAT=1")
endif()
if(GEOSPH_HAVE_CUDA)
  list(GET CUDAToolkit_INCLUDE_DIRS 0 _cuda_inc)
  string(APPEND GEOSPH_PC_CFLAGS " -DGEOSPH_HAVE_CUDA=1 -I${_cuda_inc}")
  string(APPEND GEOSPH_PC_LIBS_PUBLIC " -L${CUDAToolkit_LIBRARY_DIR} -lcudart")
endif()
# Private (what static geosph libraries need besides): toml++ by its pkg-config name; HDF5, PETSc,
# hypre and MPI as the library files this build linked. PETSc is not named in Requires.private:
# Debian's PETSc.pc lists in its Libs.private libraries that have no development links
# (-lhdf5, -lOpenCL, ...), which would break `pkg-config --static`.
set(GEOSPH_PC_REQUIRES_PRIVATE "")
if(GEOSPH_DEPS_PREFIX)
  get_target_property(_geosph_private_libs hdf5::hdf5 IMPORTED_LOCATION)
  list(APPEND _geosph_private_libs dl m)
else()
  set(GEOSPH_PC_REQUIRES_PRIVATE "tomlplusplus")
  set(_geosph_private_libs ${HDF5_C_LIBRARIES})
endif()
if(GEOSPH_HAVE_PETSC)
  list(APPEND _geosph_private_libs ${PETSC_LINK_LIBRARIES})
endif()
if(GEOSPH_HAVE_HYPRE)
  list(APPEND _geosph_private_libs ${HYPRE_LIBRARY})
  get_target_property(_hypre_deps HYPRE::HYPRE INTERFACE_LINK_LIBRARIES)  # a CUDA-built hypre's
  foreach(_d IN LISTS _hypre_deps)                                       # CUDA libraries
    if(TARGET ${_d})
      get_target_property(_loc ${_d} IMPORTED_LOCATION)
      if(_loc)
        list(APPEND _geosph_private_libs ${_loc})
      endif()
    endif()
  endforeach()
endif()
if(MPI_C_FOUND)
  list(APPEND _geosph_private_libs ${MPI_C_LIBRARIES})
endif()
list(REMOVE_DUPLICATES _geosph_private_libs)
set(GEOSPH_PC_LIBS_PRIVATE "")
foreach(_l ${_geosph_private_libs})
  if(_l MATCHES "^(debug|optimized|general)$")
    continue()
  elseif(_l MATCHES "^/.*/lib([^/]+)\\.(so|a)$")
    get_filename_component(_dir ${_l} DIRECTORY)
    if(_dir IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)  # the linker finds it by name
      string(APPEND GEOSPH_PC_LIBS_PRIVATE " -l${CMAKE_MATCH_1}")
    else()
      string(APPEND GEOSPH_PC_LIBS_PRIVATE " ${_l}")
    endif()
  elseif(_l MATCHES "^[-/]")  # a flag or another file
    string(APPEND GEOSPH_PC_LIBS_PRIVATE " ${_l}")
  else()
    string(APPEND GEOSPH_PC_LIBS_PRIVATE " -l${_l}")
  endif()
endforeach()
string(STRIP "${GEOSPH_PC_LIBS_PRIVATE}" GEOSPH_PC_LIBS_PRIVATE)
configure_file(${PROJECT_SOURCE_DIR}/cmake/geosph.pc.in ${PROJECT_BINARY_DIR}/geosph.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/geosph.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
