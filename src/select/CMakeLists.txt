boms_layer(select
  SOURCES kernel.cpp gaussian_process.cpp hyperparameters.cpp acquisition.cpp
          selector.cpp presets.cpp synthetic.cpp
  DEPS boms_core Eigen3::Eigen)
