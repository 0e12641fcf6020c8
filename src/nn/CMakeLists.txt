
boms_layer(nn
  SOURCES device.cpp layers.cpp serialize.cpp threads.cpp
  DEPS boms_core torch)
target_link_libraries(boms_nn PUBLIC openblas)
target_precompile_headers(boms_nn PRIVATE torch_pch.hpp)
# Other torch targets reuse this PCH (same flags), so <torch/torch.h> is parsed once.
# (Executables compile with -fPIC like the library, or GCC rejects the PCH as built with other settings.)
function(boms_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM boms_nn)
  target_compile_options(${target} PRIVATE -fPIC)
endfunction()
