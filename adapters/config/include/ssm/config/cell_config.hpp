// Cell configuration files (JSON) -> the kernel's ssm_config, validated by the
// kernel. Schema: spec/cell_config.schema.json. Adapter code (may allocate,
// may throw); the kernel sees only the validated struct.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ssm/config/iso15066.hpp"
#include "ssm/json/strict.hpp"
#include "ssm/robots/urdf_chain.hpp"
#include "ssm/ssm.h"

namespace ssm::config {

// Every mistake: "<file>: <JSON pointer>: <value>: <reason>".
class ConfigError : public ssm::json::InputError {
public:
    using ssm::json::InputError::InputError;
};

struct CellConfig {
    std::string file;  // as given
    std::string name;
    std::string keypoint_set;            // "COCO18", "BODY25", "BODY25B" or "custom"
    std::vector<std::string> human;      // human type names, kernel index order
    std::vector<std::string> robot;      // robot keypoint names, kernel index order
    std::shared_ptr<ssm_config> kernel;  // validated by ssm_config_validate
    std::shared_ptr<ssm_chain> chain;    // when the robot keypoints come from joint values (validated)
    std::string chain_name;
    std::vector<std::string> joint_names;     // chain order
    std::shared_ptr<robots::UrdfChain> urdf;  // when the chain comes from a URDF (mimic joints filled by the adapter)
    std::string urdf_path;                    // that URDF, resolved against the configuration's folder
    std::optional<IsoParams> iso_params;
    std::optional<IsoResult> iso;  // when S_p came from ISO/TS 15066 terms
    std::string canonical;         // canonical JSON text (sorted keys, numbers as doubles)
    std::string hash;              // SHA-256 of `canonical`, then "\n" + `referenced` when not empty
    std::string referenced;        // "file URI sha256:H" / "mesh URI sha256:H" lines of the referenced files

    int human_index(const std::string& n) const;  // -1 when unknown
    int robot_index(const std::string& n) const;
    int joint_index(const std::string& n) const;
};

// Parses and validates; throws ConfigError. `file` labels the messages.
CellConfig parse_cell_config(const std::string& text, const std::string& file);
CellConfig load_cell_config(const std::string& path);

// Canonical form used for the hash: keys sorted, no white space, every number
// as a binary64 in shortest round-trip form (so 0.10, 0.1 and 1e-1 agree).
std::string canonical_json(const nlohmann::json& j);

}  // namespace ssm::config
