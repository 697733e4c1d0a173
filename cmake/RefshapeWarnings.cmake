# refshape_set_warnings(target): the warning set every project target compiles with.
add_library(refshape_warnings INTERFACE)
target_compile_options(refshape_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion)
add_library(refshape::warnings ALIAS refshape_warnings)
