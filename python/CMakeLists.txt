# The Python module geosph (docs/api/python.md), added by cmake/GeosphPython.cmake when
# GEOSPH_PYTHON is on. Built in <build>/python/ (PYTHONPATH=<build>/python); `pip install .` (setup.py at
# the root) builds the same target and installs the file.
# The target is geosph_python (the program is `geosph`); the file geosph.<EXT_SUFFIX>.
pybind11_add_module(geosph_python MODULE NO_EXTRAS src/geosph_python.cpp)
set_target_properties(geosph_python PROPERTIES OUTPUT_NAME geosph)
target_link_libraries(geosph_python PRIVATE geosph::scene)
target_compile_definitions(geosph_python PRIVATE GEOSPH_PYTHON_VERSION="${PROJECT_VERSION}")

if(GEOSPH_TESTS)
  # The external seepage column from Python against its closed form (python/tests/).
  add_test(NAME python_external_seepage
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/external_seepage_test.py)
  set_tests_properties(python_external_seepage PROPERTIES LABELS "python" TIMEOUT 120
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:geosph_python>;OMP_NUM_THREADS=2;${GEOSPH_TEST_ENVIRONMENT}")
  # A case file built by the scene module and stepped from Python: the CI Brazilian disc's B1.
  add_test(NAME python_solid_case
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/solid_case_test.py)
  set_tests_properties(python_solid_case PROPERTIES LABELS "python" TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:geosph_python>;OMP_NUM_THREADS=2;${GEOSPH_TEST_ENVIRONMENT}")
  # A coupled case file from Python: a column's geostatic stage and excavation, then steps.
  add_test(NAME python_water_case
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/water_case_test.py)
  set_tests_properties(python_water_case PROPERTIES LABELS "python" TIMEOUT 120
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:geosph_python>;OMP_NUM_THREADS=2;${GEOSPH_TEST_ENVIRONMENT}")
  # `pip install .` into a fresh venv, then examples/python/*.py against that install.
  add_test(NAME python_pip_examples
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../tests/package/run_pip_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/pip-work ${Python3_EXECUTABLE})
  set_tests_properties(python_pip_examples PROPERTIES LABELS "python;package" TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=2;${GEOSPH_TEST_ENVIRONMENT}")
endif()
