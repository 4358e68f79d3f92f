# Test suite. Tests are built without the kernel's strict flags (as F Prime
# builds flight code stricter than its tests) but with -Wall -Wextra.
find_package(GTest REQUIRED)
find_package(rapidcheck CONFIG REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Under the sanitizers the tests' own code is compiled at -O1 (ASan's advice):
# about a third less compile time for the suite's largest files, while the
# kernel and the adapters they test keep their own -O2 (only targets of this
# folder take it). At -O1 GCC 12 warns falsely inside libstdc++'s <regex>.
if(SSM_SANITIZE)
  add_compile_options(-O1 -Wno-maybe-uninitialized)
endif()

set(SSM_TEST_RC_PARAMS "max_success=300 seed=20261213" CACHE STRING "RapidCheck parameters for ctest")

function(ssm_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ssm::kernel GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  if(SSM_COVERAGE)
    target_compile_options(${name} PRIVATE --coverage)
    target_link_options(${name} PRIVATE --coverage)
  endif()
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
endfunction()

ssm_gtest(test_paper_tables unit/test_paper_tables.cpp)
ssm_gtest(test_config_validation unit/test_config_validation.cpp)
# REQ-KER-074: the ISA the kernel was configured for, so the test checks
# that the kernel names it (the test itself is compiled for the baseline).
target_compile_definitions(test_config_validation PRIVATE SSM_TEST_KERNEL_ARCH="${SSM_KERNEL_ARCH}")
ssm_gtest(test_monitor unit/test_monitor.cpp)
ssm_gtest(test_channel unit/test_channel.cpp)
target_link_libraries(test_monitor PRIVATE ssm::kernel_internal)

add_executable(test_properties property/test_properties.cpp property/test_mode_model.cpp property/test_channel_model.cpp)
target_link_libraries(test_properties PRIVATE ssm::kernel ssm::kernel_internal ssm::adapter_reference rapidcheck rapidcheck_gtest GTest::gtest GTest::gtest_main)
if(SSM_COVERAGE)
  target_compile_options(test_properties PRIVATE --coverage)
  target_link_options(test_properties PRIVATE --coverage)
endif()
add_test(NAME test_properties COMMAND test_properties --gtest_brief=1)
set_tests_properties(test_properties PROPERTIES ENVIRONMENT "RC_PARAMS=${SSM_TEST_RC_PARAMS}")

# The C API is valid C99: compile a C program against it, pedantic, and run it.
add_executable(test_c_api c_api/test_c99.c)
set_source_files_properties(c_api/test_c99.c PROPERTIES COMPILE_OPTIONS "-std=c99;-pedantic-errors;-Wall;-Wextra;-Werror")
target_link_libraries(test_c_api PRIVATE ssm::kernel)
set_target_properties(test_c_api PROPERTIES LINKER_LANGUAGE CXX)
add_test(NAME test_c_api COMMAND test_c_api)
# The installed kernel as a C, CMake and pkg-config user consumes it (REQ-KER-061).
add_test(NAME test_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${PROJECT_SOURCE_DIR})

# Allocation trap with a positive control.
ssm_gtest(test_alloc_trap unit/test_alloc_trap.cpp)

# Audit of the kernel objects: no allocation or exception symbols; stack usage.
add_test(NAME audit_kernel_symbols
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_symbols.py $<TARGET_OBJECTS:ssm_kernel_audit>
  COMMAND_EXPAND_LISTS)
add_test(NAME audit_kernel_stack
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_stack.py
          --max-frame 8192 --report ${CMAKE_BINARY_DIR}/stack_usage.txt $<TARGET_OBJECTS:ssm_kernel_audit>
  COMMAND_EXPAND_LISTS)
add_test(NAME audit_kernel_includes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_includes.py ${PROJECT_SOURCE_DIR}/kernel)
add_test(NAME audit_format
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_format.py ${PROJECT_SOURCE_DIR})
add_test(NAME audit_layers
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_layers.py ${PROJECT_SOURCE_DIR})
# No function over 60 lines but the listed ones, which may not grow (REQ-ARC-002).
add_test(NAME audit_function_length
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_function_length.py ${PROJECT_SOURCE_DIR})
add_test(NAME audit_trace
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/trace_check.py --root ${PROJECT_SOURCE_DIR}
          --out ${CMAKE_BINARY_DIR}/trace_matrix.md)
# cppcheck and clang-tidy on the kernel: every finding fixed or dispositioned
# in kernel/static_analysis.json (and the gate shown to fail without one).
add_test(NAME audit_kernel_static_analysis
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/static_analysis.py --build ${CMAKE_BINARY_DIR})
add_test(NAME test_static_analysis_gate
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/test_static_analysis.py
          ${PROJECT_SOURCE_DIR}/tools/static_analysis.py ${CMAKE_BINARY_DIR})
add_test(NAME test_mutation_list
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/test_mutation_list.py ${PROJECT_SOURCE_DIR})
add_test(NAME audit_kernel_flags
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_flags.py ${CMAKE_BINARY_DIR})

# ---- adapters and the ssm command
if(SSM_BUILD_ADAPTERS)
  function(ssm_adapter_test name)
    ssm_gtest(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE ssm::adapter_config)
    target_compile_definitions(${name} PRIVATE SSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endfunction()
  ssm_adapter_test(test_iso15066 unit/test_iso15066.cpp)
  ssm_adapter_test(test_cell_config unit/test_cell_config.cpp)
  ssm_adapter_test(test_strict_json unit/test_strict_json.cpp)
  ssm_adapter_test(test_output unit/test_output.cpp)
  target_link_libraries(test_output PRIVATE ssm::adapter_output)
  ssm_adapter_test(test_cli cli/test_cli.cpp)
  ssm_adapter_test(test_fk unit/test_fk.cpp)
  target_link_libraries(test_fk PRIVATE ssm::kernel_internal ssm::adapter_robots rapidcheck rapidcheck_gtest)
  set_tests_properties(test_fk PROPERTIES ENVIRONMENT "RC_PARAMS=${SSM_TEST_RC_PARAMS}")
  ssm_adapter_test(test_robot_side unit/test_robot_side.cpp)
  ssm_adapter_test(test_channel_socket unit/test_channel_socket.cpp)
  target_link_libraries(test_channel_socket PRIVATE ssm::adapter_channel)
  add_test(NAME test_monitor_stream
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_monitor_stream.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json)
  # The online pipeline (spec/channel.md): fault injection between the
  # processes (10,000 faults) and the three processes against the offline replay.
  add_test(NAME test_channel_faults
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_channel_faults.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json 10000)
  # Real-time checks (each fault answered within half the 200 ms deadline):
  # alone, so that another test's load cannot stall the monitor (a clean-clone
  # run beside test_sim_ground_truth once answered in 100.7 ms).
  set_tests_properties(test_channel_faults PROPERTIES RUN_SERIAL TRUE)
  add_test(NAME test_online
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_online.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json ${CMAKE_CURRENT_BINARY_DIR}/online)
  # A monitor stopped (SIGSTOP) twice for 0.6 s: with one socket the joint
  # messages fill its queue and frames are refused; with --listen-joints none.
  add_test(NAME test_online_stall
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_online_stall.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json ${CMAKE_CURRENT_BINARY_DIR}/online_stall)
  add_test(NAME test_perceive_folder
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_perceive_folder.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json ${CMAKE_CURRENT_BINARY_DIR}/perceive_folder)
  # The same with the robot mask from the robot's joint reports (REQ-CHN-015).
  add_test(NAME test_perceive_folder_mask
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_perceive_folder.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json ${CMAKE_CURRENT_BINARY_DIR}/perceive_folder_mask mask)
  add_test(NAME test_outputs
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_outputs.py $<TARGET_FILE:ssm>
            ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json)
  add_test(NAME test_robustness
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/robustness/robustness.py run $<TARGET_FILE:ssm>)
  add_test(NAME test_naoqi_bridge
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/robots/test_naoqi_bridge.py
            $<TARGET_FILE:ssm> ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json)
  target_link_libraries(test_robot_side PRIVATE ssm::adapter_robots)
  # Simulation and replay; the 200-approach ground-truth test is its own entry
  # (about a minute under the sanitizers) so that ctest -j runs it beside the rest.
  add_executable(test_sim sim/test_sim.cpp)
  target_link_libraries(test_sim PRIVATE ssm::kernel ssm::adapter_pipeline GTest::gtest GTest::gtest_main)
  target_compile_options(test_sim PRIVATE -Wall -Wextra)
  target_compile_definitions(test_sim PRIVATE SSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME test_sim COMMAND test_sim --gtest_brief=1 --gtest_filter=-GroundTruth.*)
  add_test(NAME test_sim_ground_truth COMMAND test_sim --gtest_filter=GroundTruth.TwoHundred*)
  add_test(NAME test_sim_ground_truth_errors COMMAND test_sim --gtest_filter=GroundTruth.FiftyApproaches*)
  add_executable(test_sim_robots sim/test_sim_robots.cpp)
  target_link_libraries(test_sim_robots PRIVATE ssm::kernel ssm::adapter_pipeline GTest::gtest GTest::gtest_main)
  target_compile_options(test_sim_robots PRIVATE -Wall -Wextra)
  target_compile_definitions(test_sim_robots PRIVATE SSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME test_sim_robots COMMAND test_sim_robots --gtest_brief=1)
  if(SSM_WITH_REALSENSE)
    add_executable(test_capture realsense/test_capture.cpp)
    target_link_libraries(test_capture PRIVATE ssm::adapter_realsense ssm::adapter_sim ssm::adapter_pipeline GTest::gtest
                          GTest::gtest_main)
    target_compile_options(test_capture PRIVATE -Wall -Wextra)
    add_test(NAME test_capture COMMAND test_capture --gtest_brief=1)
  endif()
  add_executable(test_urdf_geometry sim/test_urdf_geometry.cpp)
  target_link_libraries(test_urdf_geometry PRIVATE ssm::kernel ssm::adapter_sim ssm::adapter_config GTest::gtest GTest::gtest_main)
  target_compile_options(test_urdf_geometry PRIVATE -Wall -Wextra)
  target_compile_definitions(test_urdf_geometry PRIVATE SSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME test_urdf_geometry COMMAND test_urdf_geometry --gtest_brief=1)
  # The Debian interpreter, which sees python3-pil (a pyenv or venv may not).
  find_program(SSM_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT SSM_DEBIAN_PYTHON)
    set(SSM_DEBIAN_PYTHON ${Python3_EXECUTABLE})
  endif()
  add_test(NAME test_evidence
    COMMAND ${SSM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/evidence/test_evidence.py
            $<TARGET_FILE:ssm> ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json ${CMAKE_BINARY_DIR})
  add_test(NAME test_evidence_headline
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/evidence/test_headline.py $<TARGET_FILE:ssm> ${CMAKE_BINARY_DIR})
  add_test(NAME test_plots_chromium
    COMMAND ${SSM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sim/test_plots_chromium.py
            $<TARGET_FILE:ssm> ${PROJECT_SOURCE_DIR}/examples/paper/scenario_a.json)
  ssm_adapter_test(test_perception unit/test_perception.cpp)
  target_link_libraries(test_perception PRIVATE ssm::adapter_perception ssm::adapter_config)
  find_package(urdfdom REQUIRED)
  ssm_adapter_test(test_urdf unit/test_urdf.cpp)
  target_link_libraries(test_urdf PRIVATE ssm::adapter_robots ${urdfdom_LIBRARIES})
  target_include_directories(test_urdf PRIVATE ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(test_cli PRIVATE ssm_cli)
  if(SSM_WITH_REALSENSE)
    target_compile_definitions(test_cli PRIVATE SSM_TEST_WITH_REALSENSE)
  endif()
  target_link_libraries(test_cli PRIVATE ssm::adapter_perception)
  add_test(NAME test_install_ssm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install_ssm.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  # The cell loader (C, CMake and pkg-config consumers) and the Python package
  # (pytest, tests/python) from one `cmake --install` of this build (REQ-CLI-012/013).
  add_test(NAME test_install_python COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install_python.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  ssm_adapter_test(test_verify cli/test_verify.cpp)
  target_link_libraries(test_verify PRIVATE ssm_cli ssm::adapter_verify)
  add_test(NAME test_trace_checker
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/trace/test_trace_check.py ${PROJECT_SOURCE_DIR}/tools/trace_check.py)
endif()
# The configuration schema against the shipped and the bad configurations
# (Debian's python3 with python3-jsonschema, installed by scripts/setup.sh).
add_test(NAME audit_config_schema COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/audit/check_schema.py ${PROJECT_SOURCE_DIR})

# The proof checker's static refusals, each shown to fire on a planted mutant
# (needs no prover).
add_test(NAME test_proof_checker COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/proofs/test_proof_checker.py
         ${PROJECT_SOURCE_DIR}/proofs/check_proofs.py)

# Machine-checked proofs (Gappa + Coq certificates, Coq, spin), compared with
# proofs/results.json. Runs about 40 s.
find_program(SSM_GAPPA gappa)
find_program(SSM_COQC coqc)
find_program(SSM_SPIN spin)
if(SSM_GAPPA AND SSM_COQC AND SSM_SPIN)
  add_test(NAME proofs COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/proofs/check_proofs.py)
  set_tests_properties(proofs PROPERTIES TIMEOUT 900)
else()
  message(WARNING "gappa, coqc or spin missing: the proofs test is not registered (scripts/setup.sh proofs)")
endif()

# The longest tests start first under ctest -j (a clean checkout has no cost
# data from earlier runs, so ctest would otherwise start them in file order and
# one could run alone at the end): seconds measured under the sanitizers.
foreach(t_cost test_sim_ground_truth:215 test_evidence:173 proofs:165 test_robustness:160 test_sim_ground_truth_errors:95
        test_sim:87 test_online:80 test_plots_chromium:55 test_online_stall:40 test_channel_faults:40)
  string(REPLACE ":" ";" t_cost "${t_cost}")
  list(GET t_cost 0 t_name)
  list(GET t_cost 1 t_seconds)
  if(TEST ${t_name})
    set_tests_properties(${t_name} PROPERTIES COST ${t_seconds})
  endif()
endforeach()
