// One strict way in for URDF files (spec/urdf.md). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <string>
#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include "ssm/robots/urdf_chain.hpp"

namespace ssm::robots {

// Reads `path` as a regular file of at most 16 MiB, checks its XML against the
// rules of spec/urdf.md (REQ-ROB-007: one <robot>, unique link and joint names,
// one parent per link, no cycle, mimic joints naming another existing joint,
// collision geometry of a known type with positive finite sizes and mesh
// scales), parses it with liburdfdom and refuses the model when the library
// dropped any <collision> element the XML has. Every refusal is a UrdfError
// naming the file and the link or joint; liburdfdom's own log lines never
// reach stderr (its first error is quoted in the refusal instead).
urdf::ModelInterfaceSharedPtr load_urdf(const std::string& path);

}  // namespace ssm::robots
