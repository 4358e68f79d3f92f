// Implements: REQ-PER-001
// SPDX-License-Identifier: Apache-2.0
#include "ssm/perception/openpose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ssm/json/strict.hpp"
#include "ssm/model/body.hpp"

namespace ssm::perception {
namespace {
using nlohmann::json;

// Through the strict reader (REQ-INP-001): a second "people" array or a
// second key anywhere is refused, never last-wins; special files refused.
json parse_file(const std::string& path) {
    try {
        return ssm::json::parse_file(path);
    } catch (const ssm::json::InputError& e) {
        throw PoseError(e.what());
    }
}

// Keys written by OpenPose 1.0 to 1.7 (--write_json); anything else is refused.
const std::set<std::string> kTopKeys = {"version", "people", "part_candidates"};
const std::set<std::string> kPersonKeys = {"person_id",
                                           "pose_keypoints_2d",
                                           "face_keypoints_2d",
                                           "hand_left_keypoints_2d",
                                           "hand_right_keypoints_2d",
                                           "pose_keypoints_3d",
                                           "face_keypoints_3d",
                                           "hand_left_keypoints_3d",
                                           "hand_right_keypoints_3d",
                                           "pose_keypoints",
                                           "face_keypoints",
                                           "hand_left_keypoints",
                                           "hand_right_keypoints"};
// COCO keypoint results and annotation files (cocodataset.org/#format-data).
const std::set<std::string> kCocoTopKeys = {"info", "licenses", "images", "annotations", "categories"};
const std::set<std::string> kCocoEntryKeys = {"id",    "image_id", "category_id", "keypoints", "num_keypoints",
                                              "score", "bbox",     "area",        "iscrowd",   "segmentation"};

// Unknown keys through the strict reader's own check (Obj::finish).
void only_keys(const json& o, const std::set<std::string>& keys, const std::string& file, const std::string& ptr) {
    try {
        ssm::json::Obj obj(file, o, ptr);
        for (const auto& k : keys)
            obj.mark(k);
        obj.finish();
    } catch (const ssm::json::InputError& e) {
        throw PoseError(e.what());
    }
}

long integer_of(const json& v, const std::string& where) {
    try {
        return static_cast<long>(ssm::json::integer_at("", "", v, INT64_MIN, INT64_MAX));
    } catch (const ssm::json::InputError& e) {
        throw PoseError(where + ": " + e.value() + ": " + e.reason());
    }
}

// Natural order: digit runs compare by value (cam01.9 < cam01.10).
bool natural_less(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
            size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie])))
                ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je])))
                ++je;
            const std::string na = a.substr(i, ie - i), nb = b.substr(j, je - j);
            const std::string sa = na.substr(std::min(na.find_first_not_of('0'), na.size()));
            const std::string sb = nb.substr(std::min(nb.find_first_not_of('0'), nb.size()));
            if (sa.size() != sb.size())
                return sa.size() < sb.size();
            if (sa != sb)
                return sa < sb;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j])
                return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

}  // namespace

PoseModel pose_model_from_name(const std::string& n) {
    if (n == "BODY25")
        return PoseModel::Body25;
    if (n == "COCO18")
        return PoseModel::Coco18;
    if (n == "BODY25B")
        return PoseModel::Body25B;
    if (n == "COCO17")
        return PoseModel::Coco17;
    throw PoseError("unknown pose model '" + n + "' (BODY25, COCO18, BODY25B, COCO17)");
}

const char* pose_model_name(PoseModel m) {
    switch (m) {
        case PoseModel::Coco18:
            return "COCO18";
        case PoseModel::Body25B:
            return "BODY25B";
        case PoseModel::Coco17:
            return "COCO17";
        case PoseModel::Body25:
            break;
    }
    return "BODY25";
}

const std::vector<std::string>& pose_model_names(PoseModel m) {
    switch (m) {
        case PoseModel::Body25:
            return model::body25_names();
        case PoseModel::Coco18:
            return model::coco18_names();
        case PoseModel::Body25B:
            return model::body25b_names();
        case PoseModel::Coco17:
            return model::coco17_names();
    }
    return model::body25_names();
}

namespace {

// One entry of /people: its keypoints (n of them) and its optional person_id.
Person2D read_person(const json& person, const std::string& path, size_t p, size_t n) {
    const std::string where = path + ": /people/" + std::to_string(p);
    if (!person.is_object() || (!person.contains("pose_keypoints_2d") && !person.contains("pose_keypoints")))
        throw PoseError(where + "/pose_keypoints_2d: missing");
    only_keys(person, kPersonKeys, path, "/people/" + std::to_string(p));
    if (person.contains("pose_keypoints_2d") && person.contains("pose_keypoints"))
        throw PoseError(where +
                        "/pose_keypoints: both pose_keypoints (1.0) and pose_keypoints_2d: which one holds the pose?");
    const json& k = person.contains("pose_keypoints_2d") ? person["pose_keypoints_2d"] : person["pose_keypoints"];
    if (!k.is_array())
        throw PoseError(where + "/pose_keypoints_2d: not a list");
    if (k.size() != 3 * n)
        throw PoseError(where + "/pose_keypoints_2d: " + std::to_string(k.size()) + " numbers, " +
                        std::to_string(3 * n) + " expected for this model (" + std::to_string(n) + " keypoints x 3)");
    Person2D out;
    if (person.contains("person_id")) {
        // OpenPose writes [id] (-1 without tracking); a bare integer is accepted too.
        const json& id = person["person_id"];
        if (id.is_array()) {
            if (id.size() != 1)
                throw PoseError(where + "/person_id: " + ssm::json::show(id) + ": must hold one integer");
            out.person_id = integer_of(id[0], where + "/person_id/0");
        } else {
            out.person_id = integer_of(id, where + "/person_id");
        }
    }
    for (size_t i = 0; i < n; ++i) {
        for (size_t c = 0; c < 3; ++c)
            if (!k[3 * i + c].is_number())
                throw PoseError(where + "/pose_keypoints_2d/" + std::to_string(3 * i + c) + ": not a number");
        Keypoint2D kp{k[3 * i].get<double>(), k[3 * i + 1].get<double>(), k[3 * i + 2].get<double>(), false};
        if (kp.confidence < 0 || kp.confidence > 1 || !std::isfinite(kp.x) || !std::isfinite(kp.y))
            throw PoseError(where + "/pose_keypoints_2d/" + std::to_string(3 * i + 2) + ": confidence " +
                            std::to_string(kp.confidence) + " outside [0, 1]");
        kp.present = !(kp.x == 0 && kp.y == 0 && kp.confidence == 0) && kp.confidence > 0;
        out.kp.push_back(kp);
    }
    return out;
}

}  // namespace

Frame2D read_openpose(const std::string& path, PoseModel model) {
    if (model == PoseModel::Coco17)
        throw PoseError(path + ": COCO-17 files are read with read_coco17");
    const json j = parse_file(path);
    Frame2D f;
    f.file = path;
    if (!j.is_object())
        throw PoseError(path + ": not an OpenPose frame (a JSON object with \"people\")");
    if (j.contains("version")) {
        if (!j["version"].is_number())
            throw PoseError(path + ": /version: not a number");
        f.version = j["version"].get<double>();
        if (f.version < 1.0 || f.version > 1.3 + 1e-9)
            throw PoseError(path + ": /version: " + std::to_string(f.version) +
                            ": only versions 1.0 to 1.3 are supported");
    }
    if (!j.contains("people") || !j["people"].is_array())
        throw PoseError(path + ": /people: missing or not a list");
    only_keys(j, kTopKeys, path, "");
    const size_t n = pose_model_names(model).size();
    for (size_t p = 0; p < j["people"].size(); ++p)
        f.people.push_back(read_person(j["people"][p], path, p, n));
    return f;
}

std::vector<std::string> openpose_folder(const std::string& dir) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(dir))
        throw PoseError(dir + ": not a directory");
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ".json")
            files.push_back(e.path().string());
    std::sort(files.begin(), files.end(), natural_less);
    if (files.empty())
        throw PoseError(dir + ": no .json frame files");
    return files;
}

std::vector<Frame2D> read_coco17(const std::string& path) {
    const json j = parse_file(path);
    const json* list = nullptr;
    bool annotations = false;
    if (j.is_array()) {
        list = &j;
    } else if (j.is_object() && j.contains("annotations") && j["annotations"].is_array()) {
        only_keys(j, kCocoTopKeys, path, "");
        list = &j["annotations"];
        annotations = true;
    } else {
        throw PoseError(path + ": not a COCO keypoint file (a results list, or an object with \"annotations\")");
    }
    std::map<long, Frame2D> by_image;
    for (size_t a = 0; a < list->size(); ++a) {
        const json& e = (*list)[a];
        const std::string where =
            path + ": /" + (annotations ? std::string("annotations/") : std::string()) + std::to_string(a);
        if (!e.is_object() || !e.contains("keypoints") || !e["keypoints"].is_array())
            throw PoseError(where + "/keypoints: missing");
        only_keys(e, kCocoEntryKeys, path,
                  (annotations ? std::string("/annotations/") : std::string("/")) + std::to_string(a));
        if (e.contains("category_id") && integer_of(e["category_id"], where + "/category_id") != 1)
            continue;  // not a person
        const json& k = e["keypoints"];
        if (k.size() != 51)
            throw PoseError(where + "/keypoints: " + std::to_string(k.size()) + " numbers, COCO-17 has 51");
        if (!e.contains("image_id"))
            throw PoseError(where + "/image_id: missing");
        const long img = integer_of(e["image_id"], where + "/image_id");
        Person2D p;
        for (size_t i = 0; i < 17; ++i) {
            for (size_t c = 0; c < 3; ++c)
                if (!k[3 * i + c].is_number())
                    throw PoseError(where + "/keypoints/" + std::to_string(3 * i + c) + ": not a number");
            const double v = k[3 * i + 2].get<double>();
            Keypoint2D kp{k[3 * i].get<double>(), k[3 * i + 1].get<double>(), 0.0, v > 0};
            // Annotations: v = 1 (occluded) or 2 (visible) are labelled points; results: v is a score.
            kp.confidence = kp.present ? (annotations ? 1.0 : std::min(1.0, v)) : 0.0;
            p.kp.push_back(kp);
        }
        Frame2D& f = by_image[img];
        f.file = path + "#image_id=" + std::to_string(img);
        f.people.push_back(p);
    }
    std::vector<Frame2D> out;
    for (auto& [id, f] : by_image)
        out.push_back(f);
    return out;
}

}  // namespace ssm::perception
