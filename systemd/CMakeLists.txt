# systemd and udev integration: the unit, the udev rule and the example config.
# The unit in the source tree names /usr/bin and /etc (the package's layout); the installed copy
# names the configured install paths.
# The configuration goes to CMAKE_INSTALL_SYSCONFDIR: relative (etc, the default) it lands under
# the prefix like everything else, and the unit names that file; GNUInstallDirs' /etc for the
# /usr prefix is not used, as it would leave the prefix. The package sets the directory to /etc
# (absolute, staged by CPack), where windlogd looks by default (daemon/config.hpp).
if(IS_ABSOLUTE "${CMAKE_INSTALL_SYSCONFDIR}")
  set(windlogd_conf ${CMAKE_INSTALL_SYSCONFDIR}/windlogd/windlogd.conf)
else()
  set(windlogd_conf ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/windlogd/windlogd.conf)
endif()
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/windlogd.service unit_text)
string(REPLACE "/usr/bin/windlogd" "${CMAKE_INSTALL_FULL_BINDIR}/windlogd" unit_text "${unit_text}")
string(REPLACE "/etc/windlogd/windlogd.conf" "${windlogd_conf}" unit_text "${unit_text}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/windlogd.service CONTENT "${unit_text}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/windlogd.service)

# Destinations relative to the install prefix, so that staged installs (--prefix, DESTDIR,
# CPack) keep everything inside their tree: with prefix /usr (the package) these are
# /usr/lib/systemd/system and /usr/lib/udev/rules.d, which systemd and udev read (Debian 12's
# `pkg-config --variable=systemdsystemunitdir systemd` says /lib/..., the same directory on a
# merged-/usr system and read as well on a split one); with /usr/local, /usr/local/lib/...
set(WINDLOG_SYSTEMD_UNIT_DIR lib/systemd/system CACHE STRING
  "Where the unit is installed, relative to CMAKE_INSTALL_PREFIX")
set(WINDLOG_UDEV_RULES_DIR lib/udev/rules.d CACHE STRING
  "Where the udev rule is installed, relative to CMAKE_INSTALL_PREFIX")
foreach(dir WINDLOG_SYSTEMD_UNIT_DIR WINDLOG_UDEV_RULES_DIR)
  if(IS_ABSOLUTE "${${dir}}")
    message(FATAL_ERROR "${dir}=${${dir}} must be relative to the install prefix "
      "(an absolute destination escapes --prefix, DESTDIR and CPack's staging folder)")
  endif()
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/windlogd.service DESTINATION ${WINDLOG_SYSTEMD_UNIT_DIR})
install(FILES 60-windlogd.rules DESTINATION ${WINDLOG_UDEV_RULES_DIR})
install(FILES windlogd.conf DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/windlogd)
install(FILES windlogd.conf DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME windlogd.conf.example)

# The unit's systemd-analyze exposure must stay at 2.0 or better (--threshold is the
# exposure x 10; the command exits non-zero above it). --offline reads the file, not a running
# manager, so this works in CI without systemd as PID 1.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(WINDLOG_BUILD_TESTS AND SYSTEMD_ANALYZE)
  add_test(NAME systemd_unit_security
    COMMAND ${SYSTEMD_ANALYZE} security --offline=yes --threshold=20 --no-pager
            ${CMAKE_CURRENT_SOURCE_DIR}/windlogd.service)
endif()
