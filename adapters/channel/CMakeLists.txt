# The safety channel's transport (REQ-CHN-009): UDP on the loopback interface
# and Unix datagram sockets, one message per datagram. The checks are the
# kernel's (kernel/src/channel.cpp); this only moves bytes.
add_library(ssm_adapter_channel STATIC src/socket.cpp)
add_library(ssm::adapter_channel ALIAS ssm_adapter_channel)
target_include_directories(ssm_adapter_channel PUBLIC include)
target_link_libraries(ssm_adapter_channel PUBLIC ssm::kernel)
ssm_adapter_warnings(ssm_adapter_channel)
