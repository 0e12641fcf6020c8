boms_layer(data
  SOURCES dataset.cpp d4rl_hdf5.cpp paths.cpp
  DEPS boms_core)
target_link_libraries(boms_data PRIVATE HDF5::HDF5)
