# refshape::io — reading and writing the user's files: InputError (the one-line exit-2 message), input
# limits, strict YAML, numeric CSV, atomic files, output paths (what a command may replace:
# output_path.h), temporaries (temporary.h) and stop signals (stop_signal.h). Used by sim,
# run_folder, render and experiments.
# refshape::text — header-only, std only: numbers as message text, REFSHAPE_DEMAND, io::Range and the
# config pattern's validate archive (config_archive.h); the only part the real-time shaper library may
# include, and its own include root (io/text/include): a library linking refshape::text alone cannot
# include the rest of io. The YAML archives of the same pattern (yaml_archive.h) are in refshape::io.
add_library(refshape_text INTERFACE)
add_library(refshape::text ALIAS refshape_text)
target_include_directories(refshape_text INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/text/include)

add_library(refshape_io
  src/input_error.cc
  src/atomic_file.cc
  src/file_read.cc
  src/yaml_reader.cc
  src/yaml_archive.cc
  src/csv.cc
  src/limits.cc
  src/stop_signal.cc
  src/temporary.cc
  src/output_path.cc
  src/decimal_print.cc
  src/command_exit.cc)
add_library(refshape::io ALIAS refshape_io)
target_include_directories(refshape_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_io PUBLIC refshape::text yaml-cpp Eigen3::Eigen PRIVATE refshape::warnings)

# refshape::mesh_io — a mesh file imported with assimp, bounded: the file is read once and checked by
# limits::ScanMesh before assimp parses exactly those bytes (io/mesh_file.h). For the plant's collision
# hulls and the renderer's visuals; a library of its own so that io's other users need no assimp.
add_library(refshape_mesh_io src/mesh_file.cc)
add_library(refshape::mesh_io ALIAS refshape_mesh_io)
target_link_libraries(refshape_mesh_io PUBLIC refshape::io PRIVATE assimp::assimp refshape::warnings)
