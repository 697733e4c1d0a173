# Debian's libmujoco-dev (MuJoCo >= 2.2): the second physics engine of refshape::sim
# (physics.engine: mujoco) and the peer benchmarks. REFSHAPE_WITH_MUJOCO: AUTO (the default: used
# when found), ON (required) or OFF (never looked for). Found by header and library rather than its
# mujocoConfig.cmake, which demands OpenGL (for MuJoCo's renderer) that refshape does not use.
# Sets REFSHAPE_MUJOCO_FOUND, REFSHAPE_MUJOCO_INCLUDE_DIR, REFSHAPE_MUJOCO_LIBRARY.
set(REFSHAPE_WITH_MUJOCO AUTO CACHE STRING "Build the MuJoCo engine and the MuJoCo peer benchmarks: AUTO, ON or OFF")
set_property(CACHE REFSHAPE_WITH_MUJOCO PROPERTY STRINGS AUTO ON OFF)
if(NOT REFSHAPE_WITH_MUJOCO MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "REFSHAPE_WITH_MUJOCO must be AUTO, ON or OFF, not '${REFSHAPE_WITH_MUJOCO}'")
endif()
set(REFSHAPE_MUJOCO_FOUND OFF CACHE INTERNAL "MuJoCo engine built")
if(NOT REFSHAPE_WITH_MUJOCO STREQUAL "OFF")
  find_path(REFSHAPE_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  find_library(REFSHAPE_MUJOCO_LIBRARY mujoco)
  if(REFSHAPE_MUJOCO_INCLUDE_DIR AND REFSHAPE_MUJOCO_LIBRARY)
    file(STRINGS ${REFSHAPE_MUJOCO_INCLUDE_DIR}/mujoco/mujoco.h REFSHAPE_MUJOCO_VERSION_LINE
         REGEX "^#define mjVERSION_HEADER [0-9]+")
    string(REGEX REPLACE ".* ([0-9]+)$" "\\1" REFSHAPE_MUJOCO_VERSION "${REFSHAPE_MUJOCO_VERSION_LINE}")
  endif()
  if(REFSHAPE_MUJOCO_VERSION AND REFSHAPE_MUJOCO_VERSION GREATER_EQUAL 220)
    set(REFSHAPE_MUJOCO_FOUND ON CACHE INTERNAL "MuJoCo engine built")
  elseif(REFSHAPE_WITH_MUJOCO STREQUAL "ON")
    message(FATAL_ERROR "REFSHAPE_WITH_MUJOCO=ON but MuJoCo >= 2.2 was not found (apt-get install libmujoco-dev)")
  endif()
endif()
