# The Debian package (cpack -G DEB, see tests/packaging/test_deb.sh): both programs, the desktop
# entry and icon, HO-Cap's object list and how to fetch the model files; the library
# dependencies are read off the binaries by dpkg-shlibdeps.
install(FILES ${CMAKE_CURRENT_LIST_DIR}/deb/hocap-studio.desktop DESTINATION share/applications)
install(FILES ${CMAKE_CURRENT_LIST_DIR}/deb/hocap-studio.svg DESTINATION share/icons/hicolor/scalable/apps)
install(FILES ${HOCAP_RESOURCES_DIR}/hocap-objects.tsv DESTINATION share/hocap-studio)
install(FILES ${CMAKE_CURRENT_LIST_DIR}/deb/MODELS.md ${CMAKE_SOURCE_DIR}/README.md DESTINATION share/doc/hocap-studio)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hocap-studio)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "HO-Cap Studio")
set(CPACK_PACKAGE_CONTACT "HO-Cap Studio developers <hocap-studio@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Multi-view RGB-D hand-object annotation and review (HO-Cap)")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "Turns multi-view RGB-D recordings of people handling objects into 3D hand and object\n annotations (the HO-Cap pipeline) and lets a person review and fix them. Model files are\n fetched separately: /usr/share/doc/hocap-studio/MODELS.md.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The build keeps its debug information (-g); the package does not.
set(CPACK_STRIP_FILES ON)
# Not libraries: Xvfb-less use needs nothing more, Slurm is optional (hocap submit).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "slurm-client, npm, xvfb")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
