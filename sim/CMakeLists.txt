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

# The robot description, the URDF loader and the Bullet plant. Bullet, urdfdom, TinyXML and assimp
# are PRIVATE: no type of theirs appears in a public header.
target_sources(refshape_sim PRIVATE
  src/robot_description.cc
  src/urdf_loader.cc
  src/plant.cc)
target_include_directories(refshape_sim PRIVATE ${REFSHAPE_TINYXML_INCLUDE_DIR})
target_link_libraries(refshape_sim PRIVATE
  PkgConfig::BULLET urdfdom::urdfdom_model console_bridge::console_bridge
  ${REFSHAPE_TINYXML_LIBRARY} assimp::assimp)
