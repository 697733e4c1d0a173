# Every external dependency is a Debian package installed by scripts/setup.sh.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
# Orocos KDL 1.5 (the embedded controller's own robot model); its .pc also adds Eigen's include path.
pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET orocos-kdl>=1.5)
if(REFSHAPE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(REFSHAPE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
