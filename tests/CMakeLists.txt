find_package(GTest REQUIRED)
include(GoogleTest)

# boms_test(NAME SOURCES... LIBS...): one test program per module.
function(boms_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BOMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             BOMS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

boms_test(test_core SOURCES test_core.cpp test_fields.cpp LIBS boms_core)
boms_test(test_select SOURCES test_gaussian_process.cpp test_acquisition.cpp test_selector.cpp
          test_hyperparameters.cpp LIBS boms_select)
boms_test(test_envs SOURCES test_envs.cpp LIBS boms_envs)
boms_test(test_manipulation SOURCES test_manipulation.cpp LIBS boms_envs)
boms_test(test_nn SOURCES test_nn.cpp LIBS boms_nn)
boms_torch_pch(test_nn)
boms_test(test_sac SOURCES test_sac.cpp LIBS boms_rl)
boms_torch_pch(test_sac)
boms_test(test_data SOURCES test_data.cpp LIBS boms_datagen boms_data)
boms_torch_pch(test_data)
boms_test(test_dynamics SOURCES test_dynamics.cpp LIBS boms_dynamics)
boms_torch_pch(test_dynamics)
boms_test(test_mopo_fqe SOURCES test_mopo_fqe.cpp LIBS boms_campaign)
boms_torch_pch(test_mopo_fqe)
boms_test(test_planner SOURCES test_planner.cpp LIBS boms_campaign boms_datagen boms_rl)
boms_torch_pch(test_planner)
boms_test(test_finetune SOURCES test_finetune.cpp LIBS boms_campaign)
boms_torch_pch(test_finetune)
boms_test(test_device SOURCES test_device.cpp LIBS boms_campaign)
boms_torch_pch(test_device)
boms_test(test_distance SOURCES test_distance.cpp LIBS boms_distance)
boms_torch_pch(test_distance)
# The loop layer, one program per concept (shared helpers: loop_test_util.hpp).
foreach(t test_profiles test_boms_run test_policy_cache test_rambo_candidates)
  boms_test(${t} SOURCES ${t}.cpp LIBS boms_campaign)
  boms_torch_pch(${t})
endforeach()
boms_test(test_session SOURCES test_session.cpp LIBS boms_session)
boms_test(test_batch SOURCES test_batch.cpp LIBS boms_session boms_select)
boms_test(test_bank SOURCES test_bank.cpp LIBS boms_bank)
boms_test(test_bank_build SOURCES test_bank_build.cpp LIBS boms_campaign boms_bank)
boms_torch_pch(test_bank_build)

# The bad-input corpus (tests/data/bad): every case a clear error, exit 2 (3 for duplicates).
add_test(NAME BadInputs.Corpus
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bad_inputs.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(BadInputs.Corpus PROPERTIES LABELS bad_inputs TIMEOUT 600)
add_test(NAME SelectCli.ModelDistancesEndToEnd
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/select_cli.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(SelectCli.ModelDistancesEndToEnd PROPERTIES LABELS select_cli TIMEOUT 600)
add_test(NAME DiagnosticsCli.RolloutAndModelCheck
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/diagnostics_cli.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
add_test(NAME DeviceCli.CpuIsTheDefaultAndBadDevicesAreRefused
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/device_cli.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(DeviceCli.CpuIsTheDefaultAndBadDevicesAreRefused PROPERTIES LABELS device TIMEOUT 300)
add_test(NAME CliOptions.GlobalOptionsInEitherPosition
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/cli_options.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(CliOptions.GlobalOptionsInEitherPosition PROPERTIES LABELS cli_options TIMEOUT 300)
add_test(NAME PaperClaims.MetNotMetOrOpen
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/paper_claims.py ${PROJECT_SOURCE_DIR})
set_tests_properties(PaperClaims.MetNotMetOrOpen PROPERTIES LABELS bank_tables TIMEOUT 120)
add_test(NAME Profiles.VariantsDifferOnlyWhereTheySay
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/profile_variants.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Profiles.VariantsDifferOnlyWhereTheySay PROPERTIES LABELS test_profiles TIMEOUT 60)
add_test(NAME BankEntries.UnpackedEntriesResumeABuild
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_entries.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test_tmp/bank_entries)
set_tests_properties(BankEntries.UnpackedEntriesResumeABuild PROPERTIES LABELS test_bank_build TIMEOUT 900)
add_test(NAME BankDiff.KnownChangesOfHandMadeBanks
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_diff.py ${PROJECT_SOURCE_DIR})
set_tests_properties(BankDiff.KnownChangesOfHandMadeBanks PROPERTIES LABELS bank_tables TIMEOUT 60)
add_test(NAME BankAddDistance.CopyReplaysAsItsSource
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_add_distance.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(BankAddDistance.CopyReplaysAsItsSource PROPERTIES LABELS bank_tables TIMEOUT 120)
add_test(NAME BankReading.KnownReadingsOfHandMadeBanks
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_reading.py ${PROJECT_SOURCE_DIR})
set_tests_properties(BankReading.KnownReadingsOfHandMadeBanks PROPERTIES LABELS bank_tables TIMEOUT 120)
if(BOMS_PYTHON_MODULE)
  add_test(NAME PythonModule.SessionsPosteriorErrorsBatches
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python_module.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
  # Under the sanitizers the module needs the ASan runtime loaded before the
  # interpreter's libraries ("ASan runtime does not come first"), with
  # libstdc++ beside it (the interpreter does not link it, and ASan's
  # __cxa_throw interceptor must find the real one when the module throws),
  # and Python's own allocations are not ours to report.
  set(BOMS_PYTHON_TEST_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  if(BOMS_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE BOMS_ASAN_LIB OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6
                    OUTPUT_VARIABLE BOMS_STDCXX_LIB OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND BOMS_PYTHON_TEST_ENV "LD_PRELOAD=${BOMS_ASAN_LIB}:${BOMS_STDCXX_LIB}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  set_tests_properties(PythonModule.SessionsPosteriorErrorsBatches PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "${BOMS_PYTHON_TEST_ENV}")
  # The README's (and the guide's) fenced blocks marked `fast` run as written.
  add_test(NAME ReadmeCommands.FastBlocksRun
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/readme_commands.py $<TARGET_FILE:boms>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # Its python blocks import the module: the same environment as above.
  set_tests_properties(ReadmeCommands.FastBlocksRun PROPERTIES LABELS readme TIMEOUT 300
                       ENVIRONMENT "${BOMS_PYTHON_TEST_ENV}")
  # Every option of every command in docs/GUIDE.md's tables, and none that is gone.
  add_test(NAME GuideOptions.EveryOptionDocumented
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/guide_options.py $<TARGET_FILE:boms>
                   --check ${PROJECT_SOURCE_DIR}/docs/GUIDE.md)
  set_tests_properties(GuideOptions.EveryOptionDocumented PROPERTIES LABELS readme TIMEOUT 300)
endif()

# The C++ sources formatted as the committed .clang-format says.
find_program(BOMS_CLANG_FORMAT NAMES clang-format clang-format-14)
if(BOMS_CLANG_FORMAT)
  add_test(NAME Format.SourcesMatchClangFormat
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_format.py ${BOMS_CLANG_FORMAT}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Format.SourcesMatchClangFormat PROPERTIES LABELS hygiene TIMEOUT 300)
endif()

# No function over 80 lines in src/, apps/ or python/ (signatures may wrap).
add_test(NAME Hygiene.NoFunctionOver80Lines
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/long_functions.py src apps python
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Hygiene.NoFunctionOver80Lines PROPERTIES LABELS hygiene)

# The layer order, enforced by the build (cmake/boms_layer.cmake): a layer sees
# only the headers of itself and the layers it links. Each probe is a file
# compiled against boms_select alone; the upward and torch probes must fail
# with "No such file", the downward one (the control) must build.
foreach(probe upward torch_in_select downward)
  add_library(layer_probe_${probe} OBJECT EXCLUDE_FROM_ALL layer_probes/${probe}.cpp)
  target_link_libraries(layer_probe_${probe} PRIVATE boms_select)
endforeach()
add_test(NAME Layers.UpwardIncludeDoesNotCompile
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layer_probe_upward)
set_tests_properties(Layers.UpwardIncludeDoesNotCompile PROPERTIES LABELS layers
                     PASS_REGULAR_EXPRESSION "loop/profile.hpp: No such file or directory")
add_library(layer_probe_rl_upward OBJECT EXCLUDE_FROM_ALL layer_probes/rl_upward.cpp)
target_link_libraries(layer_probe_rl_upward PRIVATE boms_rl)
add_test(NAME Layers.LearnersDoNotSeeDataGeneration
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layer_probe_rl_upward)
set_tests_properties(Layers.LearnersDoNotSeeDataGeneration PROPERTIES LABELS layers
                     PASS_REGULAR_EXPRESSION "datagen/datasets.hpp: No such file or directory")
add_test(NAME Layers.SelectBuildsWithoutTorch
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layer_probe_torch_in_select)
set_tests_properties(Layers.SelectBuildsWithoutTorch PROPERTIES LABELS layers
                     PASS_REGULAR_EXPRESSION "torch/torch.h: No such file or directory")
add_test(NAME Layers.DownwardIncludeCompiles
         COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target layer_probe_downward)
set_tests_properties(Layers.DownwardIncludeCompiles PROPERTIES LABELS layers)
# A bank built by two MPI ranks (Debian's OpenMPI launcher, found here; install-deps
# installs openmpi-bin) equals the single-process bank. boms needs no libmpi: ranks
# read their rank from the launcher's environment and share work through claim files.
find_program(BOMS_MPIEXEC NAMES mpiexec mpirun)
if(BOMS_MPIEXEC)
  add_test(NAME BankBuild.MpiexecTwoRanksEqualOneProcess
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/mpi_bank.py ${BOMS_MPIEXEC} $<TARGET_FILE:boms>
                   ${PROJECT_BINARY_DIR}/test_tmp/mpi_bank)
  set_tests_properties(BankBuild.MpiexecTwoRanksEqualOneProcess PROPERTIES LABELS mpi TIMEOUT 900)
else()
  message(STATUS "mpiexec not found (Debian: openmpi-bin): the 2-rank bank test is not registered")
endif()
# The tables of docs/RESULTS.md regenerate from the committed banks.
if(BOMS_SANITIZE)
  # The sanitized replays are about 10x slower: the RAMBO and door tables only
  # (the same replay code as the others, on fewer banks).
  add_test(NAME BankTables.CommittedTablesRegenerate
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_tables.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR}
                   --scripts rambo_tables.sh,door_tables.sh)
  set(BOMS_TABLES_TIMEOUT 2400)
else()
  add_test(NAME BankTables.CommittedTablesRegenerate
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bank_tables.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
  set(BOMS_TABLES_TIMEOUT 1200)
endif()
set_tests_properties(BankTables.CommittedTablesRegenerate PROPERTIES LABELS bank_tables TIMEOUT ${BOMS_TABLES_TIMEOUT})
# The command line (apps/) parses and calls the library; no apps/ file includes LibTorch.
add_test(NAME Layers.AppsAreTorchFree
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/apps_torch_free.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Layers.AppsAreTorchFree PROPERTIES LABELS layers TIMEOUT 300)

# The light `boms` runs distance-file sessions alone (no boms-full, no LibTorch).
add_test(NAME LightSelect.DistanceSessionsRunWithoutTheFullBinary
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/light_select.py $<TARGET_FILE:boms> ${PROJECT_SOURCE_DIR})
set_tests_properties(LightSelect.DistanceSessionsRunWithoutTheFullBinary PROPERTIES LABELS light_select TIMEOUT 120)
