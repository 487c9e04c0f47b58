# The Python module's tests (pytest, Debian python3-pytest), one ctest per file so that ctest
# runs them in parallel; with the build tree's package on PYTHONPATH. The examples and notebooks
# are executed by test_examples.py.
foreach(file test_bound test_dem test_experiments test_examples test_api_doc)
  add_test(NAME Python.${file}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(Python.${file} PROPERTIES TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg")
endforeach()
