# Everything `cmake --install` writes besides the tools and libraries (those install where they
# are built: navforge_tool, navforge_library), and the .deb (docs/install.md).
include(CMakePackageConfigHelpers)

# find_package(navforge): the exported targets, the config that finds their dependencies, the version.
install(EXPORT navforge NAMESPACE navforge:: FILE navforgeTargets.cmake DESTINATION ${NAVFORGE_CMAKE_DIR})
configure_package_config_file(navforgeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/navforgeConfig.cmake
                              INSTALL_DESTINATION ${NAVFORGE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/navforgeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/navforgeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/navforgeConfigVersion.cmake
        DESTINATION ${NAVFORGE_CMAKE_DIR})

# The numpy reader package beside the navforge_sim module (sim/CMakeLists.txt installs that).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/navforge_data DESTINATION ${NAVFORGE_PYTHON_DIR}
        PATTERN __pycache__ EXCLUDE)
# The stages as make rules (the installed copy finds the tools in <prefix>/bin), the BERT
# vocabulary pretrain-shards reads, the docs and the example pipelines.
install(FILES ${PROJECT_SOURCE_DIR}/pipeline/mk/stages.mk ${PROJECT_SOURCE_DIR}/pipeline/mk/world.mk DESTINATION ${CMAKE_INSTALL_DATADIR}/navforge/mk)
install(FILES ${PROJECT_SOURCE_DIR}/examples/data/bert-base-uncased-vocab.txt ${PROJECT_SOURCE_DIR}/examples/data/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/navforge/data)
# The script that writes a torchvision ResNet's weights for featurize (run where torch is installed).
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/resnet_to_safetensors.py DESTINATION ${CMAKE_INSTALL_DATADIR}/navforge/scripts)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples PATTERN data EXCLUDE)

# `cpack -G DEB` in the build folder: one navforge_<version>_<arch>.deb of the install tree under
# /usr, its dependencies the runtime packages of the libraries the tools link (dpkg-shlibdeps:
# those scripts/setup.sh's -dev packages pull in), python3-numpy for the reader package and
# libopenblas0-pthread, without which Debian's libtorch multiplies matrices ~30x slower.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME navforge)
set(CPACK_PACKAGE_VENDOR navforge)
set(CPACK_PACKAGE_CONTACT "navforge developers <navforge@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "pre-training corpora for vision-and-language navigation")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, libopenblas0-pthread")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)
include(CPack)
