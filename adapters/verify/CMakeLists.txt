# `ssm verify` as a library: the kernel against the independent reference model
# on random scenes of a cell, FK against Eigen, ISO terms, compensation coverage.
add_library(ssm_adapter_verify STATIC src/verify.cpp)
add_library(ssm::adapter_verify ALIAS ssm_adapter_verify)
target_include_directories(ssm_adapter_verify PUBLIC include)
target_link_libraries(ssm_adapter_verify PUBLIC ssm::adapter_config ssm::adapter_reference ssm::adapter_robots ssm::adapter_sim)
ssm_adapter_warnings(ssm_adapter_verify)
