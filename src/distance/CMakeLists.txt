boms_layer(distance
  SOURCES model_distance.cpp variants.cpp
  DEPS boms_dynamics boms_envs boms_nn Eigen3::Eigen boms_core)
boms_torch_pch(boms_distance)
