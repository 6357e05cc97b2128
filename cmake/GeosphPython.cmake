# The Python module `geosph` (python/, docs/api/python.md): pybind11 bindings that let a Python
# pore-pressure model drive the soil through coupling::ExternalSeepage. Included by the top-level
# CMakeLists.txt after the modules and the tests.
#
# GEOSPH_PYTHON: default ON when pybind11 (CONFIG; Debian: pybind11-dev), a Python 3 with its
# headers (python3-dev) and numpy (python3-numpy) are found, OFF otherwise; OFF by default in a
# CUDA build as well (no Python user of a CUDA build yet; -DGEOSPH_PYTHON=ON builds it there, on
# the host spaces). ON with something missing is an error that names it.
include_guard(GLOBAL)

# An interpreter with numpy (the module hands numpy arrays to the model and back): Python3_EXECUTABLE
# when given, else python3 on PATH if it has numpy, else the system's /usr/bin/python3 (where
# scripts/install-deps puts python3-numpy; a python3 of pyenv or a venv may lack it).
if(NOT DEFINED Python3_EXECUTABLE)
  find_program(_geosph_python3_on_path NAMES python3 NO_CACHE)
  foreach(_geosph_py ${_geosph_python3_on_path} /usr/bin/python3)
    if(EXISTS "${_geosph_py}")
      execute_process(COMMAND "${_geosph_py}" -c "import numpy" RESULT_VARIABLE _geosph_rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(_geosph_rc EQUAL 0)
        set(Python3_EXECUTABLE "${_geosph_py}" CACHE FILEPATH "Python 3 of the geosph module (with numpy)")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
set(_geosph_python_missing "")
if(NOT Python3_FOUND)
  set(_geosph_python_missing "Python 3 with its headers (Debian: python3-dev)")
else()
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy" RESULT_VARIABLE _geosph_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT _geosph_rc EQUAL 0)
    set(_geosph_python_missing "numpy for ${Python3_EXECUTABLE} (Debian: python3-numpy; or set Python3_EXECUTABLE)")
  else()
    # After Python3: pybind11 then uses FindPython's Python3 (its "new" mode), not its own search.
    find_package(pybind11 2.6 CONFIG QUIET)
    if(NOT pybind11_FOUND)
      set(_geosph_python_missing "pybind11 (CONFIG; Debian: pybind11-dev)")
    endif()
  endif()
endif()

set(_geosph_python_default OFF)
if(NOT _geosph_python_missing AND NOT GEOSPH_HAVE_CUDA)
  set(_geosph_python_default ON)
endif()
option(GEOSPH_PYTHON "Build the Python module geosph (python/, docs/api/python.md)" ${_geosph_python_default})

if(GEOSPH_PYTHON)
  if(_geosph_python_missing)
    message(FATAL_ERROR "GEOSPH_PYTHON=ON needs ${_geosph_python_missing}")
  endif()
  message(STATUS "geosph: Python module on (Python ${Python3_VERSION} ${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
  add_subdirectory(${PROJECT_SOURCE_DIR}/python ${PROJECT_BINARY_DIR}/python)
elseif(_geosph_python_missing)
  message(STATUS "geosph: Python module off (missing: ${_geosph_python_missing})")
elseif(GEOSPH_HAVE_CUDA)
  message(STATUS "geosph: Python module off (OFF by default in a CUDA build; -DGEOSPH_PYTHON=ON builds it)")
else()
  message(STATUS "geosph: Python module off (GEOSPH_PYTHON=OFF)")
endif()
