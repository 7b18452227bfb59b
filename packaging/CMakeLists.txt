# Installation layout and the Debian package (CPack). Version comes from project() in the top-level
# CMakeLists.txt; nothing else states it.
include(GNUInstallDirs)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/displays ${PROJECT_SOURCE_DIR}/resources/presets
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hdrvr OPTIONAL)
# The README is the viewer's manual (Help → Manual); images it shows are installed beside it.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/hdrvr/manual)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DATADIR}/hdrvr/manual FILES_MATCHING PATTERN "*.png")
install(FILES hdrvr-viewer.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES hdrvr.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)

# Site configuration: /etc/hdrvr (conffiles; the displays/ folder belongs to the site's administrator,
# so nothing in it is ever owned, replaced or removed by the package).
install(FILES etc/hdrvr.conf etc/screens.json etc/pacs.json DESTINATION /etc/hdrvr)
install(DIRECTORY DESTINATION /etc/hdrvr/displays)

# Man pages and docs, compressed as Debian policy asks (gzip -9n).
foreach(page hdrvr.1 hdrvr-viewer.1)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${page}.gz
    COMMAND gzip -9nc ${CMAKE_CURRENT_SOURCE_DIR}/man/${page} > ${CMAKE_CURRENT_BINARY_DIR}/${page}.gz
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/man/${page})
  list(APPEND HDRVR_DOC_OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/${page}.gz)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endforeach()
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz
  COMMAND gzip -9nc ${CMAKE_CURRENT_SOURCE_DIR}/changelog > ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/changelog)
list(APPEND HDRVR_DOC_OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
add_custom_target(hdrvr_docs ALL DEPENDS ${HDRVR_DOC_OUTPUTS})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hdrvr)
set(CPACK_PACKAGE_VENDOR "hdrvr developers")
set(CPACK_PACKAGE_CONTACT "hdrvr developers <hdrvr@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "CT volume rendering for high-dynamic-range displays with perceptual (JND) transfer functions")
set(CPACK_PACKAGE_DESCRIPTION "hdrvr imports DICOM CT series and renders them as absolute luminance for HDR\n displays (dual modulation, HDR10/PQ) and ordinary ones, with transfer functions in the\n JND space of the DICOM Grayscale Standard Display Function, and display calibration.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # hdrvr_<version>_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # dependencies computed from the binaries (dpkg-shlibdeps)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://localhost/hdrvr")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles;${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
include(CPack)
