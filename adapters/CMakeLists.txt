# Adapters: outside the certified boundary. Each adapter is its own target and
# reaches the kernel only through its C API (kernel/include/ssm/ssm.h).
add_subdirectory(json)
add_subdirectory(output)
add_subdirectory(reference)
add_subdirectory(robots)
add_subdirectory(config)
add_subdirectory(perception)
add_subdirectory(sim)
if(SSM_WITH_REALSENSE)
  add_subdirectory(realsense)
endif()
