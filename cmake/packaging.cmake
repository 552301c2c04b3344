# Install rules and the Debian package (CPack), included by the top-level
# CMakeLists.txt.
#
#   cmake --install build --prefix /opt/hevsize     # or the default /usr/local
#   (cd build && cpack -G DEB)                      # build/hevsize_<version>_<arch>.deb
#
# Installed: the three binaries (bin/), the API's .proto files
# (share/hevsize/proto/hevsize/v1/), the README and the deployment files
# (share/doc/hevsize/, share/doc/hevsize/deploy/), the Debian copyright file
# (share/doc/hevsize/copyright) and the systemd unit
# (<prefix>/lib/systemd/system/hevsize.service, deploy/hevsize.service.in
# filled in at install time for the prefix the install really uses, so that
# `cmake --install build --prefix DIR` gets a unit whose ExecStart is
# DIR/bin/hevsize-server; nothing enables it: `systemctl enable --now hevsize`).
#
# The .deb's Maintainer: -DHEVSIZE_DEB_MAINTAINER="Name <email>", else
# $DEBFULLNAME <$DEBEMAIL> (the Debian tools' convention), else the git
# user of the checkout; its Homepage: -DHEVSIZE_HOMEPAGE=URL (left out when
# unset rather than a made-up address).
include(GNUInstallDirs)

install(TARGETS hevsize-server hevsize hevsize-engine RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/hevsize
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hevsize/proto
        FILES_MATCHING PATTERN "*.proto")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/deploy/debian/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES
          ${PROJECT_SOURCE_DIR}/deploy/Dockerfile
          ${PROJECT_SOURCE_DIR}/deploy/docker-compose.yml
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/deploy)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/kubernetes DESTINATION ${CMAKE_INSTALL_DOCDIR}/deploy)
# <prefix>/lib/systemd/system: /usr/lib/... in the package; systemd also
# reads /usr/local/lib/systemd/system (the default prefix). Configured when
# the install runs: CMAKE_INSTALL_PREFIX is then --prefix (or CPack's /usr),
# and file(INSTALL) adds DESTDIR.
install(CODE "
  set(HEVSIZE_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(HEVSIZE_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  configure_file(\"${PROJECT_SOURCE_DIR}/deploy/hevsize.service.in\"
                 \"${PROJECT_BINARY_DIR}/install-unit/hevsize.service\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE
       FILES \"${PROJECT_BINARY_DIR}/install-unit/hevsize.service\")
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}/deploy\" TYPE FILE
       FILES \"${PROJECT_BINARY_DIR}/install-unit/hevsize.service\")
")

set(CPACK_PACKAGE_NAME "hevsize")
set(CPACK_PACKAGE_VENDOR "The hevsize Authors")
set(HEVSIZE_DEB_MAINTAINER "" CACHE STRING "The .deb's Maintainer, \"Name <email>\" (default: DEBFULLNAME/DEBEMAIL, else git)")
set(HEVSIZE_HOMEPAGE "" CACHE STRING "The .deb's Homepage URL (left out when empty)")
set(_hevsize_maintainer "${HEVSIZE_DEB_MAINTAINER}")
if(NOT _hevsize_maintainer AND DEFINED ENV{DEBEMAIL})
  if(DEFINED ENV{DEBFULLNAME})
    set(_hevsize_maintainer "$ENV{DEBFULLNAME} <$ENV{DEBEMAIL}>")
  else()
    set(_hevsize_maintainer "$ENV{DEBEMAIL}")
  endif()
endif()
if(NOT _hevsize_maintainer)
  find_program(HEVSIZE_GIT git)
  if(HEVSIZE_GIT)
    execute_process(COMMAND ${HEVSIZE_GIT} -C ${PROJECT_SOURCE_DIR} config user.name
                    OUTPUT_VARIABLE _git_name OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    execute_process(COMMAND ${HEVSIZE_GIT} -C ${PROJECT_SOURCE_DIR} config user.email
                    OUTPUT_VARIABLE _git_email OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_git_name AND _git_email)
      set(_hevsize_maintainer "${_git_name} <${_git_email}>")
    endif()
  endif()
endif()
if(NOT _hevsize_maintainer)
  set(_hevsize_maintainer "The hevsize Authors")
  message(STATUS "hevsize: the .deb's Maintainer has no address: set -DHEVSIZE_DEB_MAINTAINER=\"Name <email>\" "
                 "or DEBFULLNAME/DEBEMAIL before packaging for others")
endif()
set(CPACK_PACKAGE_CONTACT "${_hevsize_maintainer}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${_hevsize_maintainer}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Sizing service for a heavy parallel hybrid truck (DP energy management, LHS+SQP sizing) over gRPC")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_GENERATOR "DEB")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
if(HEVSIZE_HOMEPAGE)
  set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${HEVSIZE_HOMEPAGE}")
endif()
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Sizing service for a heavy parallel hybrid truck (DP energy management, LHS+SQP sizing) over gRPC
 hevsize-server sizes the motor, engine, battery and final drive of a heavy
 parallel hybrid-electric truck and designs its energy management at the same
 time: dynamic programming over battery state of charge and gear for one design
 on one drive cycle, inside an optimal Latin hypercube and SQP search over eight
 scaled design variables, under performance constraints. It serves sizing
 studies over gRPC (with a dashboard, Prometheus metrics and a SQLite store of
 every evaluated design); hevsize is its command-line client and hevsize-engine
 the offline tool.")
# The shared libraries of the Debian 12 packages the binaries link, found by
# dpkg-shlibdeps (dpkg-dev) when it is installed, else this list.
find_program(HEVSIZE_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(HEVSIZE_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libc6, libstdc++6, libgcc-s1, libgrpc++1.51, libgrpc29, libprotobuf32, libabsl20220623, libsqlite3-0, libssl3, libnlopt0, libprometheus-cpp-core1.0, libprometheus-cpp-pull1.0, libcivetweb1, libcpp-httplib0.11")
endif()
include(CPack)
