# boms_layer(NAME SOURCES ... DEPS ...): one static library per layer of
# docs/ARCHITECTURE.md, named boms_<NAME>, headers included as "NAME/file.hpp".
function(boms_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  add_library(boms_${name} STATIC ${L_SOURCES})
  target_include_directories(boms_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(boms_${name} PUBLIC ${L_DEPS})
  set_target_properties(boms_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
