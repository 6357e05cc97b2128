# ctest `package_consumer` (tests/CMakeLists.txt): installs this build into a fresh prefix and uses
# it the way another project would, with no access to geosph's source or build tree:
#   1. cmake --install <build> --prefix <work>/prefix; the package files are there, the version
#      file accepts 0.1 and refuses 0.2 and 1.0;
#   2. the consumer project (tests/package/consumer, copied to <work>/src) configures with
#      find_package(GeoSPH 0.1) through CMAKE_PREFIX_PATH alone, builds, and no compile or link
#      line names the source or build tree;
#   3. the consumer runs and its checks against closed-form values pass ("geosph-consumer: OK");
#   3b. each example of examples/ named in EXAMPLES builds the same way and reports OK;
#   4. where pkg-config is installed, the same program compiled and linked with
#      `pkg-config --cflags --libs geosph` runs and passes too (skipped, saying so, without it).
# Inputs (-D): GEOSPH_SOURCE_DIR GEOSPH_BINARY_DIR WORK_DIR CONSUMER_DIR GENERATOR MAKE_PROGRAM
# CXX_COMPILER BUILD_CONFIG LIBDIR SHARED PKG_CONFIG EXAMPLES.
cmake_minimum_required(VERSION 3.24)
foreach(v GEOSPH_SOURCE_DIR GEOSPH_BINARY_DIR WORK_DIR CONSUMER_DIR GENERATOR CXX_COMPILER LIBDIR)
  if(NOT ${v})
    message(FATAL_ERROR "run_package_test.cmake: -D${v}=... missing")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(cmakedir ${prefix}/${LIBDIR}/cmake/GeoSPH)

# run(<step> <command...>): runs it in WORK_DIR, output to <step>.log; fails the test with the log.
function(run step)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE out)
  file(WRITE ${WORK_DIR}/${step}.log "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: step '${step}' failed (${rc}):\n  ${ARGN}\n${out}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

# no_tree_paths(<what> <text>): <text> names neither the source nor the build tree (the work
# folder, which lies in the build tree, blanked out first).
function(no_tree_paths what text)
  string(REPLACE "${WORK_DIR}" "<work>" text "${text}")
  foreach(dir ${GEOSPH_SOURCE_DIR} ${GEOSPH_BINARY_DIR})
    string(FIND "${text}" "${dir}" at)
    if(NOT at EQUAL -1)
      string(SUBSTRING "${text}" ${at} 200 around)
      message(FATAL_ERROR "package test: ${what} names ${dir}, which a user of the installed package does not have:\n  ...${around}...")
    endif()
  endforeach()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# ---- 1. install -------------------------------------------------------------------------------
set(config_arg "")
if(BUILD_CONFIG)
  set(config_arg --config ${BUILD_CONFIG})
endif()
run(install ${CMAKE_COMMAND} --install ${GEOSPH_BINARY_DIR} --prefix ${prefix} ${config_arg})
foreach(f ${cmakedir}/GeoSPHConfig.cmake ${cmakedir}/GeoSPHConfigVersion.cmake
          ${cmakedir}/GeoSPHTargets.cmake ${prefix}/${LIBDIR}/pkgconfig/geosph.pc
          ${prefix}/include/geosph/core/types.hpp ${prefix}/include/geosph/solid/tl/tl_solid.hpp
          ${prefix}/include/geosph/fluid/uwp.hpp ${prefix}/include/geosph/linalg/poisson_solver.hpp
          ${prefix}/include/geosph/coupling/coupled_stepper.hpp ${prefix}/include/geosph/coupling/seepage.hpp)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "package test: the install lacks ${f}")
  endif()
endforeach()
file(GLOB package_files ${cmakedir}/*.cmake ${prefix}/${LIBDIR}/pkgconfig/geosph.pc)
foreach(f ${package_files})
  file(READ ${f} text)
  no_tree_paths("installed ${f}" "${text}")
endforeach()
# Version file: 0.x releases are compatible within a minor version only.
file(READ ${cmakedir}/GeoSPHConfigVersion.cmake version_text)
string(REGEX MATCH "set\\(PACKAGE_VERSION \"([0-9.]+)\"\\)" _ "${version_text}")
set(installed_version ${CMAKE_MATCH_1})
foreach(request_ok "0.1;TRUE" "0.2;FALSE" "1.0;FALSE")
  list(GET request_ok 0 PACKAGE_FIND_VERSION)
  list(GET request_ok 1 want)
  string(REPLACE "." ";" parts ${PACKAGE_FIND_VERSION})
  list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)
  list(GET parts 1 PACKAGE_FIND_VERSION_MINOR)
  set(PACKAGE_VERSION_COMPATIBLE "")
  include(${cmakedir}/GeoSPHConfigVersion.cmake)
  if((want AND NOT PACKAGE_VERSION_COMPATIBLE) OR (NOT want AND PACKAGE_VERSION_COMPATIBLE))
    message(FATAL_ERROR "package test: GeoSPHConfigVersion.cmake (${installed_version}) says compatible=${PACKAGE_VERSION_COMPATIBLE} for a request of ${PACKAGE_FIND_VERSION}, want ${want}")
  endif()
endforeach()

# ---- 2. configure and build the consumer from a copy, against the prefix only -----------------
file(COPY ${CONSUMER_DIR}/ DESTINATION ${WORK_DIR}/src)
set(make_arg "")
if(MAKE_PROGRAM)
  set(make_arg -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
run(configure ${CMAKE_COMMAND} -S ${WORK_DIR}/src -B ${WORK_DIR}/build -G ${GENERATOR} ${make_arg}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
set(configure_out "${out}")
string(FIND "${configure_out}" "GeoSPH ${installed_version} from ${cmakedir} " at)
if(at EQUAL -1)
  message(FATAL_ERROR "package test: the consumer did not take GeoSPH ${installed_version} from ${cmakedir}:\n${configure_out}")
endif()
run(build ${CMAKE_COMMAND} --build ${WORK_DIR}/build --config Release --verbose)
no_tree_paths("the consumer's build commands" "${out}")
if(EXISTS ${WORK_DIR}/build/compile_commands.json)
  file(READ ${WORK_DIR}/build/compile_commands.json text)
  no_tree_paths("the consumer's compile_commands.json" "${text}")
endif()

# ---- 3. run it ----------------------------------------------------------------------------------
find_program(consumer geosph_consumer PATHS ${WORK_DIR}/build ${WORK_DIR}/build/Release NO_DEFAULT_PATH)
run(run_cmake_consumer ${consumer})
message(STATUS "consumer (find_package):\n${out}")
if(NOT out MATCHES "geosph-consumer: OK")
  message(FATAL_ERROR "package test: the consumer did not report OK")
endif()

# ---- 3b. the examples (examples/NAME, EXAMPLES = "NAME:program,..."), each a project of its own
# built against the prefix the same way and run; each prints "NAME: OK" when its checks pass.
string(REPLACE "," ";" EXAMPLES "${EXAMPLES}")
foreach(example ${EXAMPLES})
  string(REPLACE ":" ";" parts "${example}")
  list(GET parts 0 name)
  list(GET parts 1 program)
  file(COPY ${GEOSPH_SOURCE_DIR}/examples/${name}/ DESTINATION ${WORK_DIR}/examples/${name})
  run(configure_${name} ${CMAKE_COMMAND} -S ${WORK_DIR}/examples/${name} -B ${WORK_DIR}/examples/${name}/build
      -G ${GENERATOR} ${make_arg} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
  run(build_${name} ${CMAKE_COMMAND} --build ${WORK_DIR}/examples/${name}/build --config Release --verbose)
  no_tree_paths("the build commands of examples/${name}" "${out}")
  find_program(exe_${name} ${program} PATHS ${WORK_DIR}/examples/${name}/build ${WORK_DIR}/examples/${name}/build/Release
               NO_DEFAULT_PATH)
  run(run_${name} ${exe_${name}})
  message(STATUS "examples/${name}:\n${out}")
  if(NOT out MATCHES "${name}: OK")
    message(FATAL_ERROR "package test: examples/${name} did not report OK")
  endif()
endforeach()
# ---- 4. pkg-config ------------------------------------------------------------------------------
if(NOT PKG_CONFIG OR NOT EXISTS "${PKG_CONFIG}")
  message(STATUS "package test: pkg-config is not installed: the geosph.pc part is SKIPPED (the CMake package part passed)")
  return()
endif()
set(ENV{PKG_CONFIG_PATH} "${prefix}/${LIBDIR}/pkgconfig")
run(pkg_modversion ${PKG_CONFIG} --modversion geosph)
string(STRIP "${out}" pc_version)
if(NOT pc_version STREQUAL installed_version)
  message(FATAL_ERROR "package test: pkg-config says geosph ${pc_version}, the package is ${installed_version}")
endif()
set(static_arg --static)  # static module libraries: their dependencies are in Libs.private
if(SHARED)
  set(static_arg "")
endif()
run(pkg_flags ${PKG_CONFIG} --cflags --libs ${static_arg} geosph)
string(STRIP "${out}" pc_flags)
no_tree_paths("pkg-config --cflags --libs geosph" "${pc_flags}")
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
set(rpath_arg "")
if(SHARED)
  set(rpath_arg -Wl,-rpath,${prefix}/${LIBDIR})
endif()
run(pkg_build ${CXX_COMPILER} -std=c++17 -O2 ${WORK_DIR}/src/consumer.cpp -o ${WORK_DIR}/consumer_pc
    ${pc_flags} ${rpath_arg})
run(run_pkg_consumer ${WORK_DIR}/consumer_pc)
message(STATUS "consumer (pkg-config):\n${out}")
if(NOT out MATCHES "geosph-consumer: OK")
  message(FATAL_ERROR "package test: the pkg-config consumer did not report OK")
endif()
