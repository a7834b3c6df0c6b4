# Findccd: locate libccd (Debian package libccd-dev) without its packaged
# ccd-config.cmake, which reports version 2.0 for the 2.1 package and
# hard-codes a host libm path that breaks cross builds.
#
# Provides: ccd_FOUND, ccd_INCLUDE_DIR, ccd_LIBRARY and the imported target
# ccd::ccd. No version is reported: neither the headers nor the packaged
# metadata state the real one.

find_path(ccd_INCLUDE_DIR NAMES ccd/ccd.h)
find_library(ccd_LIBRARY NAMES ccd)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(ccd
  REQUIRED_VARS ccd_LIBRARY ccd_INCLUDE_DIR)

if(ccd_FOUND AND NOT TARGET ccd::ccd)
  add_library(ccd::ccd UNKNOWN IMPORTED)
  set_target_properties(ccd::ccd PROPERTIES
    IMPORTED_LOCATION "${ccd_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${ccd_INCLUDE_DIR}")
  # Debian builds libccd with doubles (CCD_DOUBLE in ccd/config.h); libm is
  # resolved by the toolchain, not by an absolute path.
  set_property(TARGET ccd::ccd APPEND PROPERTY INTERFACE_LINK_LIBRARIES m)
endif()
mark_as_advanced(ccd_INCLUDE_DIR ccd_LIBRARY)
