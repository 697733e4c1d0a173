# refshape::shaper — the reference-shaping law and the reference-level reaction strategies.
# Depends on Eigen only; real-time safe in every step().
add_library(refshape_shaper
  src/switching.cc
  src/reference_shaper.cc)
add_library(refshape::shaper ALIAS refshape_shaper)
target_include_directories(refshape_shaper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_shaper PUBLIC Eigen3::Eigen PRIVATE refshape::warnings)
