// OpenPose --write_json frames (versions 1.0 to 1.3; BODY_25, COCO-18, and
// BODY_25B chosen by configuration, never guessed from the length) and COCO-17
// keypoint files (results lists and annotation files), as named 2D keypoints.
// Adapter code; errors name the file and the field.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace ssm::perception {

struct PoseError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

enum class PoseModel { Body25, Coco18, Body25B, Coco17 };
PoseModel pose_model_from_name(const std::string& n);  // BODY25, COCO18, BODY25B, COCO17
const char* pose_model_name(PoseModel m);              // the inverse

// Keypoint names of a model in its order, in the names of the cell
// configuration's keypoint sets (COCO18 / BODY25): nose, neck, r_shoulder, ...
const std::vector<std::string>& pose_model_names(PoseModel m);

struct Keypoint2D {
    double x = 0, y = 0, confidence = 0;  // pixels; confidence 0 = missing
    bool present = false;                 // OpenPose 0,0,0 and COCO v = 0 are missing
};
struct Person2D {
    std::vector<Keypoint2D> kp;  // in pose_model_names(model) order
    long person_id = -1;
};
struct Frame2D {
    std::string file;
    double version = 0;
    std::vector<Person2D> people;
};

Frame2D read_openpose(const std::string& path, PoseModel model);
// The frame files of a folder (*.json), in natural name order.
std::vector<std::string> openpose_folder(const std::string& dir);
// COCO-17: a results list [{image_id, keypoints, score}] or an annotation file
// {"annotations": [...]}; one Frame2D per image_id, in image_id order.
std::vector<Frame2D> read_coco17(const std::string& path);

}  // namespace ssm::perception
