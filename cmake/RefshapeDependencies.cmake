# Every external dependency is a Debian package installed by scripts/setup.sh.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# CRC-32 of every file of a run folder, in its manifest.json (sim/run_writer.h).
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
if(REFSHAPE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(REFSHAPE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Physics: Bullet in DOUBLE precision. find_package(Bullet) would pick the single-precision libraries
# and Debian's BulletConfig-float64.cmake has relative paths, so use pkg-config: bullet-float64 adds
# -DBT_USE_DOUBLE_PRECISION together with the -float64 libraries (mixing the two is a silent ABI break).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# URDF parsing. urdfdom logs through console_bridge (captured by the loader); its XML layer is
# TinyXML 1, which the loader also uses for a pre-pass (file order of joints, line numbers).
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_library(REFSHAPE_TINYXML_LIBRARY tinyxml REQUIRED)
find_path(REFSHAPE_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
# Collision meshes (convex hulls) and render visuals.
find_package(assimp REQUIRED)
# The embedded controller's own robot model: Orocos KDL 1.5 (Debian liborocos-kdl-dev; kdl_parser is
# not used, it drags in ROS: robot_model.cc converts a RobotDescription to a KDL::Tree itself).
pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET orocos-kdl>=1.5)
# render/: an offscreen GL context -- OSMesa (default; its library also exports the gl* entry points)
# or EGL surfaceless (libegl-dev + libopengl via glvnd; for Mesa >= 25.1, which dropped OSMesa) --
# plus libpng and assimp.
set(REFSHAPE_GL_BACKEND "osmesa" CACHE STRING "Offscreen GL context for render/: osmesa or egl")
set_property(CACHE REFSHAPE_GL_BACKEND PROPERTY STRINGS osmesa egl)
if(REFSHAPE_GL_BACKEND STREQUAL "egl")
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
elseif(REFSHAPE_GL_BACKEND STREQUAL "osmesa")
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
else()
  message(FATAL_ERROR "REFSHAPE_GL_BACKEND must be osmesa or egl, not '${REFSHAPE_GL_BACKEND}'")
endif()
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
find_package(assimp REQUIRED)
