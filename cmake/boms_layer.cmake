# boms_layer(NAME SOURCES ... DEPS ... [DIR dir]): one static library per layer
# of docs/ARCHITECTURE.md, named boms_<NAME>, headers included as "DIR/file.hpp"
# (DIR defaults to NAME).
#
# The layer order is enforced by the build: a layer's include path holds only
# its own folder (build/layers/<NAME>/<DIR> -> src/<DIR>), and its DEPS add
# theirs, so a layer sees the headers of the layers it links and no others;
# an upward include ("loop/..." from select/) does not compile (CTest
# `Layers.UpwardIncludeDoesNotCompile`).
function(boms_layer name)
  cmake_parse_arguments(L "" "DIR" "SOURCES;DEPS" ${ARGN})
  if(NOT L_DIR)
    set(L_DIR ${name})
  endif()
  set(root ${PROJECT_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${root})
  if(NOT EXISTS ${root}/${L_DIR})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${L_DIR} ${root}/${L_DIR} SYMBOLIC)
  endif()
  add_library(boms_${name} STATIC ${L_SOURCES})
  target_include_directories(boms_${name} PUBLIC ${root})
  target_link_libraries(boms_${name} PUBLIC ${L_DEPS})
  set_target_properties(boms_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
