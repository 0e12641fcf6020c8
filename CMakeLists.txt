cmake_minimum_required(VERSION 3.20)
project(boms VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BOMS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BOMS_BUILD_TESTS "Build the test suite" ON)
option(BOMS_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer targets (configure with CC=clang CXX=clang++): only the torch-free
# input readers are built (`make fuzz`, fuzz/README.md).
option(BOMS_FUZZ "Build the libFuzzer targets of the input readers only" OFF)

if(BOMS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# `make` (and so `make test` and CI) turns warnings into errors: a new warning
# fails the build. A plain cmake configure leaves them warnings (other compilers
# warn about other things).
option(BOMS_WERROR "Treat compiler warnings as errors" OFF)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports -Wrestrict, -Wstringop-overflow and -Warray-bounds inside
  # libstdc++'s operator+(const char*, std::string&&) where nothing overlaps or
  # overflows (GCC bugs 105329 and 105651, fixed in GCC 13). The sanitizer
  # build (make test-sanitize) checks bounds at run time.
  add_compile_options(-Wno-restrict -Wno-stringop-overflow -Wno-array-bounds)
endif()
if(BOMS_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

include(cmake/boms_layer.cmake)

if(BOMS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(src/core)
  add_subdirectory(src/select)
  add_subdirectory(src/session)
  add_subdirectory(src/dynamics)
  add_subdirectory(fuzz)
  return()
endif()

find_package(mujoco REQUIRED)
# The LibTorch to build against: Debian's by default (the system paths), or
# -DBOMS_TORCH_DIR= an unpacked LibTorch, a Python torch's
# torch.utils.cmake_prefix_path, or the folder holding TorchConfig.cmake
# (docs/GUIDE.md, "Training on a GPU"). CMAKE_PREFIX_PATH works as well.
set(BOMS_TORCH_DIR "" CACHE PATH "A LibTorch to build against (a prefix, or the folder of TorchConfig.cmake)")
if(BOMS_TORCH_DIR)
  if(EXISTS "${BOMS_TORCH_DIR}/TorchConfig.cmake")
    set(Torch_DIR "${BOMS_TORCH_DIR}")
  else()
    list(PREPEND CMAKE_PREFIX_PATH "${BOMS_TORCH_DIR}")
  endif()
endif()
find_package(Torch REQUIRED)
message(STATUS "LibTorch ${Torch_VERSION} from ${Torch_DIR}")
find_package(HDF5 REQUIRED COMPONENTS C)

add_subdirectory(src/core)
add_subdirectory(src/select)
add_subdirectory(src/session)
add_subdirectory(src/bank)
add_subdirectory(src/envs)
add_subdirectory(src/data)
add_subdirectory(src/nn)
add_subdirectory(src/dynamics)
add_subdirectory(src/rl)
add_subdirectory(src/datagen)
add_subdirectory(src/distance)
add_subdirectory(src/loop)
add_subdirectory(src/campaign)
add_subdirectory(apps/boms)
add_subdirectory(python)

if(BOMS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BOMS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
