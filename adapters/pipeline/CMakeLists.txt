# The pipeline as a library: frame lines through the kernel, the replay of a
# session (perception -> kernel -> simulated robot), its ground truth and plots.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(nlohmann_json 3.10 REQUIRED)
add_library(ssm_adapter_pipeline STATIC src/frames.cpp src/replay.cpp src/ground_truth.cpp src/plot.cpp src/online.cpp
            src/live_folder.cpp)
add_library(ssm::adapter_pipeline ALIAS ssm_adapter_pipeline)
target_include_directories(ssm_adapter_pipeline PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ssm_adapter_pipeline PUBLIC ssm::adapter_config ssm::adapter_perception ssm::adapter_robots
                      ssm::adapter_sim ssm::adapter_json ssm::adapter_output nlohmann_json::nlohmann_json ${OpenCV_LIBS})
ssm_adapter_warnings(ssm_adapter_pipeline)
