// The online pipeline's shared pieces (cmd_online.cpp): stream ids and
// endpoint configurations, and `ssm monitor --listen`. Adapter code.
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <iosfwd>

#include "cli.hpp"
#include "ssm/ssm.h"

namespace ssm::cli {

// The three processes' ids on the channel (spec/channel.md).
constexpr uint32_t kPerceptionId = 1, kMonitorId = 2, kRobotId = 3;

struct ChannelStream {
    ssm_channel_config cfg;
};
// One stream's endpoint configuration: --max-delay and --timeout (ms) when
// given, else the defaults; validated by the kernel (a refusal is a usage
// error naming the field).
ChannelStream stream_config(uint32_t kind, uint32_t src, uint32_t dst, uint32_t items, const Args& a,
                            double max_delay_ms, double timeout_ms, double hold_s);

// A joint-valued cell (the robot's keypoints by the kernel's FK), or a usage
// error (its option named first, when there is one): every online process
// needs the robot's joint values.
void need_chain(const config::CellConfig& cc, const std::string& option = "");

// `ssm monitor CONFIG --listen ADDR --decisions-to ADDR`.
int monitor_listen(const Args& a, const config::CellConfig& cc, std::ostream& out, std::ostream& err);

}  // namespace ssm::cli
