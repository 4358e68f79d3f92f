find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# PNG through libpng (src/png.cpp), not OpenCV's imgcodecs: that module links GDAL and
# its hundred libraries into every command.
find_package(OpenCV REQUIRED COMPONENTS core)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
add_library(ssm_adapter_perception STATIC src/camera.cpp src/openpose.cpp src/lift.cpp src/session.cpp src/tracking.cpp
            src/png.cpp)
add_library(ssm::adapter_perception ALIAS ssm_adapter_perception)
target_include_directories(ssm_adapter_perception PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ssm_adapter_perception PUBLIC ssm::adapter_model ssm::adapter_json ssm::adapter_output Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                      PRIVATE PNG::PNG)
ssm_adapter_warnings(ssm_adapter_perception)
