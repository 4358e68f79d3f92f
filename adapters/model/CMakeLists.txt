# The one model of human bodies (keypoint sets, groups, default limbs) that
# configuration, perception, simulation and replay share. No dependencies.
add_library(ssm_adapter_model STATIC src/body.cpp)
add_library(ssm::adapter_model ALIAS ssm_adapter_model)
target_include_directories(ssm_adapter_model PUBLIC include)
ssm_adapter_warnings(ssm_adapter_model)
