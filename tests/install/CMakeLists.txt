# The install rules (cmake/DemlaInstall.cmake) checked end to end: install into a fresh
# prefix, then build and run a consumer project that uses find_package(demla). Not under
# the sanitizers (the consumer is built without them).
if(NOT DEMLA_SANITIZE AND TARGET demla)
  set(python_args "")
  if(DEMLA_PYTHON)  # the installed Python module too
    set(python_args -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_DIR=${DEMLA_PYTHON_INSTALL_DIR})
  endif()
  add_test(NAME Install.ConsumerBuildsAgainstTheInstalledTree
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} ${python_args}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(Install.ConsumerBuildsAgainstTheInstalledTree PROPERTIES TIMEOUT 300)
endif()
