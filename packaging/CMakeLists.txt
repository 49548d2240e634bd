# What a lab PC gets from the Debian package (./scripts/package.sh -> build/hilstation_<version>_amd64.deb):
# the binary (daemon/), the session files and docs under share/, the rights to run a session
# without root (the hilstation group's rtprio and memlock, a udev rule example for the radio),
# and a systemd template unit that runs one session file and stops it with the safe stop.
include(GNUInstallDirs)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/config
        FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/matlab/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/matlab)
install(FILES 99-hilstation-radio.rules DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/udev)
# The console page (share/hilstation/web, where `hilstation run` looks for it) with the npm
# files it loads (scripts/install-web.sh installed them): Open MCT's dist and three's module.
set(web ${PROJECT_SOURCE_DIR}/web)
install(FILES ${web}/index.html DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/web)
install(DIRECTORY ${web}/src DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/web)
install(DIRECTORY ${web}/node_modules/openmct/dist
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/web/node_modules/openmct OPTIONAL)
install(FILES ${web}/node_modules/three/build/three.module.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hilstation/web/node_modules/three/build OPTIONAL)

# The package installs under /usr; the unit names the binary there. Units and PAM limits live
# where systemd and pam_limits read them, whatever the prefix.
set(HILSTATION_PACKAGE_PREFIX /usr)
configure_file(hilstation@.service.in ${CMAKE_CURRENT_BINARY_DIR}/hilstation@.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hilstation@.service DESTINATION lib/systemd/system)
install(FILES limits.conf DESTINATION /etc/security/limits.d RENAME hilstation.conf)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hilstation)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "hilstation developers <hilstation@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "ground-station daemon for spacecraft hardware-in-the-loop testbeds")
set(CPACK_PACKAGE_DESCRIPTION
    "Runs the spacecraft model and fault-tolerant control laws at a fixed rate against reaction-wheel and air-bed valve boards over a serial radio, with a board emulator for sessions without hardware.")
set(CPACK_PACKAGING_INSTALL_PREFIX ${HILSTATION_PACKAGE_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # hilstation_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The shared libraries the binary links (OpenCV, spdlog, fmt, toml++, libserialport, ...) become
# Depends through dpkg-shlibdeps; adduser is for the maintainer script.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "octave, gnuplot-nox")  # matlab/load_run.m, plot_run.m
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
