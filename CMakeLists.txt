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
option(SSM_WITH_REALSENSE "Live capture through librealsense2 (not a Debian package: scripts/build_librealsense.sh)" OFF)

if(SSM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(SSM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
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
