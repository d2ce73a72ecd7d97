# The Debian package (docs/packaging.md): what `cpack -G DEB` puts in windlogd_<version>_<arch>.deb
# besides what the modules install, and the test that staged installs stay inside their prefix.
# scripts/package configures a Release build for it (prefix /usr, configuration in /etc, no tests
# or benchmarks) and runs cpack there.

# The package's documentation: the copyright file and the changelog Debian packages carry
# (a native package, so changelog.gz), and the two pages the unit and the package refer to.
set(WINDLOG_PACKAGE_MAINTAINER
  "windlogd maintainers <maintainers@users.noreply.windlogd.example>" CACHE STRING
  "Maintainer field of the Debian package and signature of its changelog entry")
set(package_doc_dir ${PROJECT_BINARY_DIR}/packaging)
# The entry's date honours SOURCE_DATE_EPOCH (string(TIMESTAMP) reads it), for reproducible builds.
string(TIMESTAMP WINDLOG_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(${PROJECT_SOURCE_DIR}/packaging/changelog.in ${package_doc_dir}/changelog @ONLY)
# gzip -9n: maximal compression and no name or time stamp in the header (lintian checks both).
execute_process(COMMAND gzip -9nf ${package_doc_dir}/changelog RESULT_VARIABLE gzip_rc)
if(NOT gzip_rc EQUAL 0)
  message(FATAL_ERROR "gzip -9n ${package_doc_dir}/changelog failed (${gzip_rc})")
endif()
install(FILES ${PROJECT_SOURCE_DIR}/packaging/copyright ${package_doc_dir}/changelog.gz
  ${PROJECT_SOURCE_DIR}/docs/operations.md ${PROJECT_SOURCE_DIR}/docs/packaging.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The rule postinst uses to decide whether to start the service (packaging/meter-configured).
install(PROGRAMS ${PROJECT_SOURCE_DIR}/packaging/meter-configured
  DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/windlogd)

# CPack's DEB generator.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME windlogd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${WINDLOG_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "wind station daemon for the Lutron AM-4204 anemometer")
# The extended description, in lines under 80 columns (CPack indents each for the control file).
string(JOIN "\n" CPACK_PACKAGE_DESCRIPTION
  "windlogd records a Lutron AM-4204 hot-wire anemometer into SQLite sessions,"
  "refits the Olesen turbulence spectrum as data arrive, and streams a synthesized"
  "2-D wind field over a WebSocket to renderers; a browser renderer, MQTT"
  "publishing and a JSON API come with it. The package also holds the"
  "command-line tool windlog and the meter simulator am4204-sim.")
# The package's paths are the configured ones, which the unit and windlogd's web root name
# (cpack in a build for /usr/local makes a /usr/local package, not a broken /usr one).
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # windlogd_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies come from dpkg-shlibdeps on the binaries; adduser is what postinst and
# postrm run (deb-systemd-helper comes with an essential package).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS adduser)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/packaging/conffiles ${PROJECT_SOURCE_DIR}/packaging/postinst
  ${PROJECT_SOURCE_DIR}/packaging/prerm ${PROJECT_SOURCE_DIR}/packaging/postrm)
# Maintainer scripts 0755 and the other control files 0644, whatever the checkout's modes.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR})
include(CPack)

# A staged install stays inside its tree: cmake --install with --prefix, and with DESTDIR, of
# this very build, then every file it wrote must be under the stage (packaging/test-install-prefix).
# Only in the builds that have every installed program (not the sanitizer presets).
if(WINDLOG_BUILD_TESTS AND NOT WINDLOG_SANITIZE AND NOT WINDLOG_SANITIZE_THREAD
   AND NOT WINDLOG_FUZZ)
  add_test(NAME install_stays_in_prefix
    COMMAND bash ${PROJECT_SOURCE_DIR}/packaging/test-install-prefix ${PROJECT_BINARY_DIR})
  set_tests_properties(install_stays_in_prefix PROPERTIES TIMEOUT 120 LABELS packaging)
endif()
