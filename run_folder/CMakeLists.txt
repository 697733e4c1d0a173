# refshape::run_record — what a run recorded, in memory: the tick sample and the record (record.h), the
# metrics computed from it (metrics.h) and the scene of its bodies (scene.h). Eigen and the standard
# library only: the simulator links this, not the folder format below.
add_library(refshape_run_record
  record/src/scene.cc
  record/src/metrics.cc)
add_library(refshape::run_record ALIAS refshape_run_record)
target_include_directories(refshape_run_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/record/include)
target_link_libraries(refshape_run_record PUBLIC Eigen3::Eigen PRIVATE refshape::warnings)

# refshape::run_folder — the run folder, its one format for every writer and reader: the writer (of
# the record, its metrics and the scene above), the column and metric schema, manifest.json (sizes,
# CRC-32) and its verification, and the reader that render and the experiments use. Format:
# run_folder/README.md.
# No Bullet, KDL, urdfdom or GL: what it needs is io, Eigen, yaml-cpp and zlib.
add_library(refshape_run_folder
  src/manifest.cc
  src/schema.cc
  src/writer.cc
  src/reader.cc)
add_library(refshape::run_folder ALIAS refshape_run_folder)
target_include_directories(refshape_run_folder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_run_folder
  PUBLIC refshape::run_record refshape::io Eigen3::Eigen PRIVATE yaml-cpp ZLIB::ZLIB refshape::warnings)
