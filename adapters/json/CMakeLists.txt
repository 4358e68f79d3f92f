# The one strict reader for every JSON input (REQ-INP-001..REQ-INP-004):
# bounded, special-file-proof file reading, duplicate keys refused at every
# depth, nesting bounded, typed accessors that refuse unknown keys.
find_package(nlohmann_json 3.10 REQUIRED)
add_library(ssm_adapter_json STATIC src/strict.cpp)
add_library(ssm::adapter_json ALIAS ssm_adapter_json)
target_include_directories(ssm_adapter_json PUBLIC include)
target_link_libraries(ssm_adapter_json PUBLIC nlohmann_json::nlohmann_json)
ssm_adapter_warnings(ssm_adapter_json)
if(SSM_COVERAGE)
  target_compile_options(ssm_adapter_json PRIVATE --coverage)
endif()
