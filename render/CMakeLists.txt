# refshape::render — offscreen rendering of a recorded run: the recorded-run reader, an OpenGL 3.3
# core renderer behind a GlContext interface (OSMesa, or EGL surfaceless: REFSHAPE_GL_BACKEND), camera,
# text overlay font, PNG (libpng) and MP4 (the ffmpeg program over a pipe).
#
# Two parts (render/README.md "Why a module"): refshape_render, a static library without any GL
# (mesh loading and preparation, camera, frame loop, outputs), and refshape_render_gl, a MODULE
# (librefshape_render_gl.so) holding every OpenGL call and the context backend, which
# refshape_render dlopens on the first CreateOffscreenContext(). A program linking refshape::render
# therefore maps libOSMesa / libLLVM only when it renders.
add_library(refshape_render
  src/camera.cc
  src/image.cc
  src/text.cc
  src/mesh.cc
  src/mesh_simplify.cc
  src/renderer.cc
  src/gl_loader.cc
  src/video_writer.cc
  src/run_renderer.cc)
add_library(refshape::render ALIAS refshape_render)
target_include_directories(refshape_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(refshape_render
  PUBLIC refshape::io refshape::run_folder Eigen3::Eigen
  PRIVATE refshape::mesh_io PkgConfig::LIBPNG assimp::assimp ${CMAKE_DL_LIBS} refshape::warnings)

# The GL module. Built beside the executables' folders as lib/refshape/ (bin/refshape and
# tests/<program> both find it at <exe dir>/../lib/refshape/, as an installed bin/refshape does).
# It links the GL backend and the C++ runtime only (-z defs: an unresolved refshape symbol is a
# link error, not a failure at dlopen), and exports one symbol.
add_library(refshape_render_gl MODULE src/gl_renderer.cc)
target_include_directories(refshape_render_gl PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  $<TARGET_PROPERTY:refshape::run_folder,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:refshape::run_record,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:refshape::io,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:refshape::text,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(refshape_render_gl PRIVATE Eigen3::Eigen refshape::warnings)
# Not under sanitizers (the asan preset): clang's sanitizer runtimes live in the executable, which
# resolves the module's __asan_*/__sanitizer_* references when it is loaded.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(refshape_render_gl PRIVATE LINKER:-z,defs)
endif()
set_target_properties(refshape_render_gl PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/refshape
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Whatever links refshape::render can render: the module is built with it.
add_dependencies(refshape_render refshape_render_gl)
install(TARGETS refshape_render_gl LIBRARY DESTINATION lib/refshape)

# The GL context backend (see gl_context.h). Exactly one is linked: both libraries export gl*.
if(REFSHAPE_GL_BACKEND STREQUAL "egl")
  target_sources(refshape_render_gl PRIVATE src/gl_context_egl.cc)
  target_link_libraries(refshape_render_gl PRIVATE OpenGL::EGL OpenGL::OpenGL)
else()
  target_sources(refshape_render_gl PRIVATE src/gl_context_osmesa.cc)
  target_link_libraries(refshape_render_gl PRIVATE PkgConfig::OSMESA)
endif()
