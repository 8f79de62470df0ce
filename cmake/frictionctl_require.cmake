# frictionctl_require(<package> <debian-package> [find_package arguments...])
#
# find_package(<package> ...) that, when the package is missing, stops with one line naming the
# Debian package that provides it, instead of CMake's page about <package>Config.cmake and
# CMAKE_PREFIX_PATH. scripts/install-deps installs all of them.
macro(frictionctl_require _fc_pkg _fc_deb)
  find_package(${_fc_pkg} ${ARGN} QUIET)
  if(NOT ${_fc_pkg}_FOUND)
    # The leading space keeps CMake from wrapping the line.
    message(FATAL_ERROR " frictionctl needs ${_fc_pkg}, which CMake did not find: install the Debian package ${_fc_deb} (apt-get install ${_fc_deb}, or scripts/install-deps for all of them)")
  endif()
endmacro()
