# An independent reference model of the kernel's decision (tests, fuzzing, ssm verify).
add_library(ssm_adapter_reference STATIC src/reference_model.cpp)
add_library(ssm::adapter_reference ALIAS ssm_adapter_reference)
target_include_directories(ssm_adapter_reference PUBLIC include)
target_link_libraries(ssm_adapter_reference PUBLIC ssm::kernel)
ssm_adapter_warnings(ssm_adapter_reference)
