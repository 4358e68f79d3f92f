# A C-only project that uses the installed kernel through its CMake package.
# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.22)
project(ssm_consumer LANGUAGES C)
set(CMAKE_C_STANDARD 11)
find_package(ssm_kernel 0.1 CONFIG REQUIRED)
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE ssm::kernel)
add_executable(consumer_shared consumer.c)
target_link_libraries(consumer_shared PRIVATE ssm::kernel_shared)
