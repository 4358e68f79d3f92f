# The one output module (REQ-OUT-001..REQ-OUT-003): every file and folder the
# commands write goes through it (unique temporary, checked writes, fsync,
# atomic rename; folders never replace what they must not).
add_library(ssm_adapter_output STATIC src/atomic.cpp)
add_library(ssm::adapter_output ALIAS ssm_adapter_output)
target_include_directories(ssm_adapter_output PUBLIC include)
ssm_adapter_warnings(ssm_adapter_output)
if(SSM_COVERAGE)
  target_compile_options(ssm_adapter_output PRIVATE --coverage)
endif()
