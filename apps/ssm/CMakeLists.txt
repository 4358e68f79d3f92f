add_library(ssm_cli STATIC cli.cpp cmd_matrix.cpp cmd_monitor.cpp cmd_iso.cpp cmd_calibrate.cpp cmd_lift.cpp cmd_verify.cpp cmd_simulate.cpp cmd_replay.cpp cmd_compensate.cpp cmd_evidence.cpp cmd_capture.cpp cmd_online.cpp cmd_run.cpp)
target_include_directories(ssm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ssm_cli PUBLIC ssm::adapter_config ssm::adapter_perception ssm::adapter_pipeline ssm::adapter_verify
                      ssm::adapter_channel)
if(SSM_WITH_REALSENSE)
  target_link_libraries(ssm_cli PUBLIC ssm::adapter_realsense)
  target_compile_definitions(ssm_cli PRIVATE SSM_HAVE_REALSENSE=1)
endif()
ssm_adapter_warnings(ssm_cli)
add_executable(ssm main.cpp)
target_link_libraries(ssm PRIVATE ssm_cli)
# The heavy headers every command includes, parsed once (build time of the main command).
target_precompile_headers(ssm_cli PRIVATE <nlohmann/json.hpp> <Eigen/Geometry> <string> <vector> <map> <ostream>)
# The command installs on its own (component ssm); everything it needs at run
# time is compiled in or named on its command line (ssm evidence: --build).
install(TARGETS ssm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ssm)
