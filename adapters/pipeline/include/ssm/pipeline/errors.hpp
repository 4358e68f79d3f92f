// The error of a pipeline request that does not fit its inputs (a pair that
// names no keypoint, open loop without a joint log, a configuration without
// the session's robot chain): the caller's mistake, not a bad input file.
// `ssm` reports it as a usage error (exit 2). Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <stdexcept>

namespace ssm::pipeline {

struct RequestError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace ssm::pipeline
