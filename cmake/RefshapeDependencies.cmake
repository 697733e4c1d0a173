# Every external dependency is a Debian package installed by scripts/setup.sh.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
if(REFSHAPE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(REFSHAPE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# The embedded controller's own robot model: Orocos KDL 1.5 (Debian liborocos-kdl-dev; kdl_parser is
# not used, it drags in ROS: robot_model.cc converts a RobotDescription to a KDL::Tree itself).
pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET orocos-kdl>=1.5)
