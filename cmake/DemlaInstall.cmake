# Install rules: `cmake --install BUILD --prefix P` puts the `demla` command in P/bin, the
# data in P/share/demla, the public headers in P/include/demla/{text,la,dem,experiments,compare},
# the libraries in P/lib, and a CMake package (demlaConfig.cmake, exported targets demla::text,
# demla::la, demla::dem, demla::io, demla::experiments, demla::compare) in P/lib/cmake/demla, so
# another project does `find_package(demla)` and links demla::dem.
# The package finds demla's Debian dependencies again (find_dependency): the libraries are
# static and their private dependencies are needed at link time.
include(CMakePackageConfigHelpers)

set_target_properties(demla_text PROPERTIES EXPORT_NAME text)
set_target_properties(demla_la PROPERTIES EXPORT_NAME la)
set_target_properties(demla_dem PROPERTIES EXPORT_NAME dem)
set_target_properties(demla_io PROPERTIES EXPORT_NAME io)
set_target_properties(demla_experiments PROPERTIES EXPORT_NAME experiments)
set_target_properties(demla_compare PROPERTIES EXPORT_NAME compare)
set_target_properties(demla_options PROPERTIES EXPORT_NAME options)

install(TARGETS demla_text demla_la demla_dem demla_io demla_experiments demla_compare demla_options
        EXPORT demlaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS demla RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The project's data (scenes, gates, calibration, reference tables) as P/share/demla, which the
# installed program finds beside itself (dem::project_data_dir).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demla)
foreach(lib_dir common limit_analysis dem dem/laws dem/io dem/experiments compare)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${lib_dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

set(DEMLA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/demla)
install(EXPORT demlaTargets NAMESPACE demla:: DESTINATION ${DEMLA_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/demlaConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/demlaConfig.cmake
                              INSTALL_DESTINATION ${DEMLA_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/demlaConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/demlaConfig.cmake ${PROJECT_BINARY_DIR}/demlaConfigVersion.cmake
        DESTINATION ${DEMLA_INSTALL_CMAKEDIR})
