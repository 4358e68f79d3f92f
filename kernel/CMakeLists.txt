# The certified boundary. C++17, no heap, no exceptions, no RTTI, freestanding
# headers only. See spec/CAVEATS.md.
set(SSM_KERNEL_SOURCES src/config.cpp src/monitor.cpp src/names.cpp src/fk.cpp src/channel.cpp)

# Implements: REQ-KER-046 (kernel/src formatted by the root .clang-format and
# clean under the root .clang-tidy; tests/audit/check_format.py, tools/static_analysis.py)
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
# Implements: REQ-KER-074 (the ISA option; the kernel names it, ssm_kernel_isa)
if(SSM_KERNEL_ARCH)
  list(APPEND SSM_KERNEL_FLAGS -march=${SSM_KERNEL_ARCH})
endif()
set(SSM_KERNEL_FLAGS ${SSM_KERNEL_FLAGS} PARENT_SCOPE)

add_library(ssm_kernel STATIC ${SSM_KERNEL_SOURCES})
add_library(ssm::kernel ALIAS ssm_kernel)
target_include_directories(ssm_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(ssm_kernel PRIVATE ${SSM_KERNEL_FLAGS})

# The kernel's white-box tests only (tests/unit, tests/property): the internal
# header kernel/src/internal.hpp. Not installed, not part of the C API.
add_library(ssm_kernel_internal INTERFACE)
add_library(ssm::kernel_internal ALIAS ssm_kernel_internal)
target_include_directories(ssm_kernel_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ssm_kernel_internal INTERFACE ssm_kernel)

# Implements: REQ-KER-061
# The shared library (REQ-KER-061): position-independent, SONAME from the
# project version (0.x: major.minor), hidden visibility and a version script
# so that only the ssm_* C API is exported, linked by the C driver so that it
# needs nothing beyond libc (the kernel uses no libstdc++ symbol).
set(SSM_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set(SSM_SOVERSION ${SSM_SOVERSION} PARENT_SCOPE)
add_library(ssm_kernel_shared SHARED ${SSM_KERNEL_SOURCES})
add_library(ssm::kernel_shared ALIAS ssm_kernel_shared)
target_include_directories(ssm_kernel_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(ssm_kernel_shared PRIVATE ${SSM_KERNEL_FLAGS})
set_target_properties(ssm_kernel_shared PROPERTIES
  OUTPUT_NAME ssm_kernel VERSION ${PROJECT_VERSION} SOVERSION ${SSM_SOVERSION}
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ssm_kernel.map)
target_link_options(ssm_kernel_shared PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/ssm_kernel.map)
if(NOT SSM_SANITIZE AND NOT SSM_FUZZ AND NOT SSM_COVERAGE)
  # Every symbol resolved at link time (sanitizer and coverage runtimes are
  # resolved by the executable, so only plain builds can demand this).
  target_link_options(ssm_kernel_shared PRIVATE -Wl,--no-undefined -Wl,-z,defs)
endif()

# Installation (REQ-KER-061): headers, both libraries, a relocatable CMake
# package and pkg-config file. `cmake --install BUILD --prefix P` with any P.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(FILES include/ssm/ssm.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ssm COMPONENT kernel)
install(TARGETS ssm_kernel ssm_kernel_shared
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT kernel
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT kernel NAMELINK_COMPONENT kernel)
set(_ssm_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/ssm_kernel)
set(_ssm_pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH SSM_CONFIG_TO_PREFIX /p/${_ssm_cmakedir} /p)
file(RELATIVE_PATH SSM_PC_TO_PREFIX /p/${_ssm_pcdir} /p)
configure_file(cmake/ssm_kernelConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ssm_kernelConfig.cmake @ONLY)
configure_file(cmake/ssm_kernel.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ssm_kernel.pc @ONLY)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ssm_kernelConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ssm_kernelConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ssm_kernelConfigVersion.cmake
  DESTINATION ${_ssm_cmakedir} COMPONENT kernel)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ssm_kernel.pc DESTINATION ${_ssm_pcdir} COMPONENT kernel)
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
