# The certified boundary. C++17, no heap, no exceptions, no RTTI, freestanding
# headers only. See spec/CAVEATS.md.
set(SSM_KERNEL_SOURCES src/config.cpp src/monitor.cpp src/names.cpp src/fk.cpp)

# Strict warning set and code-generation rules for the kernel only.
# Implements: REQ-KER-040
set(SSM_KERNEL_FLAGS
  -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -fno-math-errno -ffp-contract=off -fno-finite-math-only -fno-associative-math
  -Wall -Wextra -Wpedantic -Werror -Wconversion -Wsign-conversion -Wshadow
  -Wdouble-promotion -Wold-style-cast -Wcast-align -Wcast-qual -Wundef
  -Wnull-dereference -Wvla -Wfloat-conversion -Wswitch-enum -Wmissing-declarations)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 vectorizes at -O2 only with a cheap cost model; the inner loop
  # needs the dynamic one (clang vectorizes at -O2 already).
  list(APPEND SSM_KERNEL_FLAGS -ftree-vectorize -fvect-cost-model=dynamic)
  list(APPEND SSM_KERNEL_FLAGS -Wstack-usage=8192 -Wuseless-cast -Wduplicated-cond -Wlogical-op)
endif()
set(SSM_KERNEL_FLAGS ${SSM_KERNEL_FLAGS} PARENT_SCOPE)

add_library(ssm_kernel STATIC ${SSM_KERNEL_SOURCES})
add_library(ssm::kernel ALIAS ssm_kernel)
target_include_directories(ssm_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(ssm_kernel PRIVATE ${SSM_KERNEL_FLAGS})
if(SSM_COVERAGE)
  target_compile_options(ssm_kernel PRIVATE --coverage)
  target_link_options(ssm_kernel PUBLIC --coverage)
endif()

# The same sources without sanitizers or coverage, with stack usage reports:
# tests inspect these objects (nm: no allocation, no exceptions; -fstack-usage).
# Implements: REQ-KER-045
add_library(ssm_kernel_audit OBJECT ${SSM_KERNEL_SOURCES})
target_include_directories(ssm_kernel_audit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(ssm_kernel_audit PRIVATE ${SSM_KERNEL_FLAGS} -O2 -fno-sanitize=all)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(ssm_kernel_audit PRIVATE -fstack-usage -fcallgraph-info=su)
endif()
