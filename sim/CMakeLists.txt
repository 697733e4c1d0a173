# refshape::sim — file formats and input checking, the offline replay, and (issue 3) the Bullet plant,
# sensors, embedded controller, tick loop, recorder and metrics.
add_library(refshape_sim
  src/io/input_error.cc
  src/io/atomic_file.cc
  src/io/yaml_reader.cc
  src/io/csv.cc
  src/replay.cc)
add_library(refshape::sim ALIAS refshape_sim)
target_include_directories(refshape_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_sim
  PUBLIC refshape::shaper yaml-cpp Eigen3::Eigen
  PRIVATE refshape::warnings)

# The embedded controller's own robot model (Orocos KDL, PRIVATE: no KDL type in a public header),
# the fixed joint PD controller, the differential IK and the nominal trajectory.
target_sources(refshape_sim PRIVATE
  src/robot_description.cc
  src/robot_model.cc
  src/embedded_controller.cc
  src/differential_ik.cc
  src/trajectory.cc)
target_link_libraries(refshape_sim PRIVATE PkgConfig::OROCOS_KDL)
