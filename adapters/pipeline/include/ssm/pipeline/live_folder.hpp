// A session folder written live (`ssm perceive --source folder:DIR`,
// REQ-CHN-014): OpenPose --write_json files in DIR/keypoints and aligned
// depth PNGs in DIR/depth, found as they are completed. Adapter code (Linux
// inotify).
// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ssm/pipeline/replay.hpp"

namespace ssm::pipeline {

struct LiveFrame {
    std::string stem;        // the frame's number, as in both names
    std::string keypoints;   // DIR/keypoints/STEM_keypoints.json
    std::string depth;       // DIR/depth/STEM.png
    int64_t capture_ns = 0;  // the depth file's modification time, on CLOCK_MONOTONIC
};

// What the watcher passed over, each with a line for the user.
struct LiveCounts {
    size_t out_of_order = 0;  // a frame whose number is not above the last one's
    size_t unpaired = 0;      // one file of a frame whose other one did not come within the pair timeout
    size_t ignored = 0;       // a file named neither STEM_keypoints.json nor STEM.png (hidden files are not counted)
};

class LiveFolder {
public:
    // Watches DIR/keypoints and DIR/depth (both must exist); only files
    // completed from now on count (closed after writing, or renamed into
    // place). Throws std::runtime_error naming the folder on failure.
    LiveFolder(const std::string& dir, int64_t pair_timeout_ns);
    ~LiveFolder();
    LiveFolder(const LiveFolder&) = delete;
    LiveFolder& operator=(const LiveFolder&) = delete;

    // The next frame whose two files are complete, waiting up to wait_ms;
    // nullopt when none came. What it passed over is counted and described
    // in notes (one line each).
    std::optional<LiveFrame> next(int wait_ms, std::vector<std::string>& notes);
    const LiveCounts& counts() const { return counts_; }

private:
    struct Pending {
        bool keypoints = false, depth = false;
        int64_t first_ns = 0;
    };
    void read_events(std::vector<std::string>& notes);
    void expire(int64_t now, std::vector<std::string>& notes);
    std::optional<LiveFrame> ready(std::vector<std::string>& notes);

    std::string dir_;
    int64_t pair_timeout_ns_;
    int fd_ = -1, wd_keypoints_ = -1, wd_depth_ = -1;
    std::map<std::pair<uint64_t, std::string>, Pending> pending_;  // by number, then name
    std::optional<uint64_t> last_;
    LiveCounts counts_;
};

// Frames of a live folder as a replay source (frame k is frames->at(k), its
// time its capture time in seconds): what the Perceiver lifts. The caller
// keeps in *frames what it will ask for (ssm perceive: the current frame).
ReplaySource live_source(const perception::Session& meta, std::shared_ptr<const std::vector<LiveFrame>> frames);

}  // namespace ssm::pipeline
