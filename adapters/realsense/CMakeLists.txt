# Live capture through librealsense2 (REQ-PER-007): only with
# -DSSM_WITH_REALSENSE=ON, since the SDK is not a Debian package
# (scripts/build_librealsense.sh builds it; see README.md).
find_package(realsense2 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(nlohmann_json 3.10 REQUIRED)
add_library(ssm_adapter_realsense STATIC src/capture.cpp)
add_library(ssm::adapter_realsense ALIAS ssm_adapter_realsense)
target_include_directories(ssm_adapter_realsense PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ssm_adapter_realsense PUBLIC realsense2::realsense2 ssm::adapter_perception nlohmann_json::nlohmann_json ${OpenCV_LIBS})
ssm_adapter_warnings(ssm_adapter_realsense)
