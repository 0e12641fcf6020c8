// main() of the network benchmarks: `--device=cpu|cuda|cuda:N` (default cpu)
// selects the device of nn/device.hpp, and every other argument goes to
// Google Benchmark. The device is printed in the run's context, so a CPU and
// a GPU run of one program can be told apart (docs/PERFORMANCE.md).
#pragma once

#include <benchmark/benchmark.h>

#include <cstring>
#include <string>
#include <vector>

#include "nn/device.hpp"

namespace boms::bench {

inline int main_with_device(int argc, char** argv) {
  std::vector<char*> rest;
  std::string device = "cpu";
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--device=", 9) == 0) {
      device = argv[i] + 9;
    } else {
      rest.push_back(argv[i]);
    }
  }
  nn::set_device(device, "--device");
  benchmark::AddCustomContext("device", nn::device_name());
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace boms::bench

#define BOMS_BENCHMARK_MAIN() \
  int main(int argc, char** argv) { return boms::bench::main_with_device(argc, argv); }
