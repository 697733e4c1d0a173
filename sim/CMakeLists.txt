# refshape::sim — file formats and input checking, the offline replay, the Bullet plant, sensors, the
# embedded controller and its own robot model (KDL), the tick loop, recorder and metrics.
add_library(refshape_sim
  src/replay.cc
  src/robot_profile.cc
  src/robot_cache.cc
  src/scenario.cc
  src/sensor_model.cc
  src/robot_description.cc
  src/urdf_loader.cc
  src/plant.cc
  src/obstacle_motion.cc
  src/robot_model.cc
  src/embedded_controller.cc
  src/differential_ik.cc
  src/trajectory.cc
  src/tick_strategy.cc
  src/tick_loop.cc
  src/simulation.cc)
add_library(refshape::sim ALIAS refshape_sim)
target_include_directories(refshape_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet, urdfdom, TinyXML, assimp and KDL are PRIVATE: no type of theirs appears in a public header
# (io/mesh_file.h, refshape::mesh_io, only names assimp's aiScene, for the two mesh loaders).
target_include_directories(refshape_sim PRIVATE ${REFSHAPE_TINYXML_INCLUDE_DIR})
target_link_libraries(refshape_sim
  PUBLIC refshape::shaper refshape::io refshape::run_folder yaml-cpp Eigen3::Eigen
  PRIVATE refshape::mesh_io refshape::warnings PkgConfig::BULLET urdfdom::urdfdom_model console_bridge::console_bridge
          ${REFSHAPE_TINYXML_LIBRARY} assimp::assimp PkgConfig::OROCOS_KDL)
