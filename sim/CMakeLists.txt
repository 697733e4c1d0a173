# refshape::sim — file formats and input checking, the offline replay, the Bullet plant, sensors, the
# embedded controller and its own robot model (KDL), the tick loop, recorder and metrics. It links the
# record (refshape::run_record), not the folder format: writing a run's folder is refshape::sim_run.
add_library(refshape_sim
  src/replay.cc
  src/robot_profile.cc
  src/robot_cache.cc
  src/scenario.cc
  src/sensor_model.cc
  src/robot_description.cc
  src/urdf_loader.cc
  src/plant.cc
  src/plant_factory.cc
  src/obstacle_kind.cc
  src/obstacle_motion.cc
  src/robot_model.cc
  src/embedded_controller.cc
  src/controller_registry.cc
  src/differential_ik.cc
  src/trajectory.cc
  src/tick_strategy.cc
  src/strategy_registry.cc
  src/tick_loop.cc
  src/simulation.cc)
add_library(refshape::sim ALIAS refshape_sim)
target_include_directories(refshape_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet, urdfdom, TinyXML, assimp and KDL are PRIVATE: no type of theirs appears in a public header
# (io/mesh_file.h, refshape::mesh_io, only names assimp's aiScene, for the two mesh loaders).
target_include_directories(refshape_sim PRIVATE ${REFSHAPE_TINYXML_INCLUDE_DIR})
target_link_libraries(refshape_sim
  PUBLIC refshape::shaper refshape::io refshape::run_record yaml-cpp Eigen3::Eigen
  PRIVATE refshape::mesh_io refshape::warnings PkgConfig::BULLET urdfdom::urdfdom_model console_bridge::console_bridge
          ${REFSHAPE_TINYXML_LIBRARY} assimp::assimp PkgConfig::OROCOS_KDL)
# The MuJoCo engine (physics.engine: mujoco, mujoco_plant.h) when libmujoco-dev is found
# (cmake/RefshapeMujoco.cmake); without it the factory names the engines this build has.
include(${PROJECT_SOURCE_DIR}/cmake/RefshapeMujoco.cmake)
if(REFSHAPE_MUJOCO_FOUND)
  target_sources(refshape_sim PRIVATE src/mujoco_plant.cc)
  # MuJoCo's C macros stay out of the unity chunks that hold Bullet's headers.
  set_source_files_properties(src/mujoco_plant.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  target_compile_definitions(refshape_sim PRIVATE REFSHAPE_HAVE_MUJOCO=1)
  target_include_directories(refshape_sim SYSTEM PRIVATE ${REFSHAPE_MUJOCO_INCLUDE_DIR})
  target_link_libraries(refshape_sim PRIVATE ${REFSHAPE_MUJOCO_LIBRARY})
  message(STATUS "refshape::sim: MuJoCo engine (mjVERSION_HEADER ${REFSHAPE_MUJOCO_VERSION}, ${REFSHAPE_MUJOCO_LIBRARY})")
else()
  message(STATUS "refshape::sim: no MuJoCo engine (libmujoco-dev >= 2.2 not found)")
endif()

# refshape::sim_run — a scenario simulated and written as its run folder (sim/run/: RunScenario and RunPoint, what
# `refshape run` does): the simulator and the folder format together.
add_library(refshape_sim_run run/src/run_scenario.cc run/src/run_point.cc)
add_library(refshape::sim_run ALIAS refshape_sim_run)
target_include_directories(refshape_sim_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/run/include)
target_link_libraries(refshape_sim_run PUBLIC refshape::sim refshape::run_folder PRIVATE refshape::warnings)
