boms_layer(envs
  SOURCES task.cpp tasks/hopper.cpp tasks/walker2d.cpp tasks/halfcheetah.cpp tasks/inverted_pendulum.cpp
          env.cpp vec_env.cpp
  DEPS boms_core mujoco::mujoco Eigen3::Eigen)
target_compile_definitions(boms_envs PRIVATE BOMS_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
# The binary finds its assets at <bin>/../assets: copy them next to the build.
add_custom_target(boms_assets ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/assets ${PROJECT_BINARY_DIR}/assets)
add_dependencies(boms_envs boms_assets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION share/boms/assets)
