# Adapters: outside the certified boundary. Each adapter is its own target and
# reaches the kernel only through its C API (kernel/include/ssm/ssm.h).

# Implements: REQ-ARC-001 (each target links, and so may include, only what it
# lists in target_link_libraries; tests/audit/check_layers.py holds them to it)
# Implements: REQ-ARC-002 (every function of the adapters is at most 60 lines
# long, split into named steps; tests/audit/check_function_length.py)
# Implements: REQ-ARC-003 (the adapters' C++ is formatted by adapters/.clang-format,
# which inherits the root's style with 120 columns; tests/audit/check_format.py)
# One warning set for every adapter target and the command (ARCHITECTURE.md).
set(SSM_ADAPTER_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wshadow)
function(ssm_adapter_warnings target)
  target_compile_options(${target} PRIVATE ${SSM_ADAPTER_WARNINGS})
endfunction()
# Position-independent adapters: libssm_cell.so links the configuration adapter
# and what it uses (REQ-CLI-012).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_subdirectory(model)
add_subdirectory(json)
add_subdirectory(output)
add_subdirectory(reference)
add_subdirectory(robots)
add_subdirectory(config)
add_subdirectory(perception)
add_subdirectory(sim)
add_subdirectory(pipeline)
add_subdirectory(channel)
add_subdirectory(verify)
add_subdirectory(cell)
add_subdirectory(python)
if(SSM_WITH_REALSENSE)
  add_subdirectory(realsense)
endif()
