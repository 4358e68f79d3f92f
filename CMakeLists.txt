# ssm-kernel: speed and separation monitoring kernel (ISO/TS 15066).
# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.22)
project(ssm_kernel VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SSM_BUILD_TESTS "Build the test suite" ON)
option(SSM_BUILD_BENCH "Build the benchmarks" ON)
option(SSM_BUILD_ADAPTERS "Build the adapters and the ssm command" ON)
option(SSM_SANITIZE "Build everything (except the kernel audit objects) with ASan+UBSan" OFF)
option(SSM_COVERAGE "Instrument the kernel and the tests for gcov" OFF)
option(SSM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Implements: REQ-KER-074
set(SSM_KERNEL_ARCH "" CACHE STRING "Instruction set of the kernel: empty (the compiler's baseline, default) or x86-64-v3")
if(NOT SSM_KERNEL_ARCH STREQUAL "" AND NOT SSM_KERNEL_ARCH STREQUAL "x86-64-v3")
  message(FATAL_ERROR "SSM_KERNEL_ARCH=${SSM_KERNEL_ARCH}: only x86-64-v3 (or empty, the baseline) is built and tested")
endif()
option(SSM_WITH_REALSENSE "Live capture through librealsense2 (not a Debian package: scripts/build_librealsense.sh)" OFF)

if(SSM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(SSM_SANITIZE)
  # -g1 after the build type's -g: line tables only, enough for the sanitizers'
  # stack traces (file:line), and it compiles the heavy units 25-40 % faster.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(kernel)

if(SSM_BUILD_ADAPTERS)
  add_subdirectory(adapters)
  add_subdirectory(apps)
endif()

# enable_testing() before fuzz/, whose corpus replays are tests too.
if(SSM_BUILD_TESTS AND NOT SSM_FUZZ)
  enable_testing()
endif()

if(SSM_FUZZ OR SSM_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

if(SSM_BUILD_TESTS AND NOT SSM_FUZZ)
  add_subdirectory(tests)
endif()

if(SSM_BUILD_BENCH AND NOT SSM_FUZZ)
  add_subdirectory(bench)
endif()

# What this build is, for the evidence bundle (tools/evidence.py): recorded by
# the build itself, not read from the tools on PATH at report time.
# Implements: REQ-EVD-003
string(TOUPPER "${CMAKE_BUILD_TYPE}" _ssm_bt)
set(_ssm_kernel_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_ssm_bt}}")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/build_info.json CONTENT "{
 \"project_version\": \"${PROJECT_VERSION}\",
 \"build_type\": \"${CMAKE_BUILD_TYPE}\",
 \"cxx_compiler\": {\"id\": \"${CMAKE_CXX_COMPILER_ID}\", \"version\": \"${CMAKE_CXX_COMPILER_VERSION}\", \"path\": \"${CMAKE_CXX_COMPILER}\"},
 \"c_compiler\": {\"id\": \"${CMAKE_C_COMPILER_ID}\", \"version\": \"${CMAKE_C_COMPILER_VERSION}\"},
 \"options\": {\"SSM_SANITIZE\": \"${SSM_SANITIZE}\", \"SSM_COVERAGE\": \"${SSM_COVERAGE}\", \"SSM_FUZZ\": \"${SSM_FUZZ}\", \"SSM_BUILD_TESTS\": \"${SSM_BUILD_TESTS}\", \"SSM_KERNEL_ARCH\": \"${SSM_KERNEL_ARCH}\"},
 \"kernel_compile_flags\": \"$<JOIN:$<TARGET_PROPERTY:ssm_kernel,COMPILE_OPTIONS>, > ${_ssm_kernel_flags}\",
 \"kernel_compile_definitions\": \"$<JOIN:$<TARGET_PROPERTY:ssm_kernel,COMPILE_DEFINITIONS>, >\",
 \"kernel_library\": \"$<TARGET_FILE:ssm_kernel>\"
}
")
