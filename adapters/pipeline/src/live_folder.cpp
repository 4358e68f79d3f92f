// A session folder written live (REQ-CHN-014): inotify on DIR/keypoints and
// DIR/depth, a frame when both of its files are complete.
// Implements: REQ-CHN-014
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/live_folder.hpp"

#include <poll.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "ssm/perception/camera.hpp"
#include "ssm/perception/openpose.hpp"

namespace ssm::pipeline {
namespace {

constexpr const char* kKeypointsSuffix = "_keypoints.json";
constexpr size_t kMaxStemDigits = 18;  // fits in uint64_t
constexpr size_t kMaxIgnoredNamed = 10;

int64_t clock_ns(clockid_t c) {
    timespec ts{};
    clock_gettime(c, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::optional<uint64_t> stem_number(const std::string& stem) {
    if (stem.empty() || stem.size() > kMaxStemDigits)
        return std::nullopt;
    uint64_t n = 0;
    for (char c : stem) {
        if (c < '0' || c > '9')
            return std::nullopt;
        n = n * 10 + uint64_t(c - '0');
    }
    return n;
}

// The stem of a file of the kind the watch is for, or "" for another name.
std::string stem_of(const std::string& name, bool keypoints) {
    const std::string suffix = keypoints ? kKeypointsSuffix : ".png";
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        return "";
    const std::string stem = name.substr(0, name.size() - suffix.size());
    return stem_number(stem) ? stem : "";
}

// A file's modification time (CLOCK_REALTIME) on CLOCK_MONOTONIC, never after now.
int64_t monotonic_mtime(const std::string& path) {
    struct stat st {};
    const int64_t mono = clock_ns(CLOCK_MONOTONIC), real = clock_ns(CLOCK_REALTIME);
    if (stat(path.c_str(), &st) != 0)
        return mono;
    const int64_t mtime = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    return mtime >= real ? mono : mono - (real - mtime);
}

}  // namespace

LiveFolder::LiveFolder(const std::string& dir, int64_t pair_timeout_ns) : dir_(dir), pair_timeout_ns_(pair_timeout_ns) {
    fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd_ < 0)
        throw std::runtime_error(dir + ": cannot watch the folder (inotify): " + std::strerror(errno));
    const uint32_t mask = IN_CLOSE_WRITE | IN_MOVED_TO | IN_Q_OVERFLOW;
    wd_keypoints_ = inotify_add_watch(fd_, (dir + "/keypoints").c_str(), mask | IN_ONLYDIR);
    wd_depth_ = inotify_add_watch(fd_, (dir + "/depth").c_str(), mask | IN_ONLYDIR);
    if (wd_keypoints_ < 0 || wd_depth_ < 0) {
        const std::string why = std::strerror(errno);
        close(fd_);
        throw std::runtime_error(dir + "/" + (wd_keypoints_ < 0 ? "keypoints" : "depth") +
                                 ": cannot watch the folder: " + why);
    }
}

LiveFolder::~LiveFolder() { close(fd_); }

void LiveFolder::read_events(std::vector<std::string>& notes) {
    alignas(inotify_event) char buf[65536];
    for (int reads = 0; reads < 64; ++reads) {  // bounded: at most 4 MiB of events per call
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0)
            return;
        for (ssize_t at = 0; at < n;) {
            const auto* ev = reinterpret_cast<const inotify_event*>(buf + at);
            at += ssize_t(sizeof(inotify_event) + ev->len);
            if (ev->mask & IN_Q_OVERFLOW) {
                notes.push_back(dir_ + ": the kernel dropped file events: frames written meanwhile are missed");
                continue;
            }
            if (ev->len == 0 || (ev->wd != wd_keypoints_ && ev->wd != wd_depth_))
                continue;
            const bool kp = ev->wd == wd_keypoints_;
            const std::string name(ev->name), stem = stem_of(name, kp);
            if (name[0] == '.')
                continue;  // a hidden file: a producer's temporary, renamed into place when complete
            if (stem.empty()) {
                if (++counts_.ignored <= kMaxIgnoredNamed)
                    notes.push_back(
                        dir_ + (kp ? "/keypoints/" : "/depth/") + name + ": not named " +
                        (kp ? "NUMBER_keypoints.json" : "NUMBER.png") + ": ignored" +
                        (counts_.ignored == kMaxIgnoredNamed ? " (further such files are only counted)" : ""));
                continue;
            }
            Pending& p = pending_[{*stem_number(stem), stem}];
            if (!p.keypoints && !p.depth)
                p.first_ns = clock_ns(CLOCK_MONOTONIC);
            (kp ? p.keypoints : p.depth) = true;
        }
    }
}

void LiveFolder::expire(int64_t now, std::vector<std::string>& notes) {
    for (auto it = pending_.begin(); it != pending_.end();) {
        const Pending& p = it->second;
        if ((p.keypoints && p.depth) || now - p.first_ns <= pair_timeout_ns_) {
            ++it;
            continue;
        }
        ++counts_.unpaired;
        const std::string& stem = it->first.second;
        notes.push_back("frame " + stem + ": " + (p.keypoints ? "keypoints" : "depth") + " came, its " +
                        (p.keypoints ? "depth/" + stem + ".png" : "keypoints/" + stem + kKeypointsSuffix) +
                        " did not within " + std::to_string(pair_timeout_ns_ / 1000000) + " ms: not used");
        it = pending_.erase(it);
    }
}

std::optional<LiveFrame> LiveFolder::ready(std::vector<std::string>& notes) {
    // Lowest number first; each pass removes one entry, so at most pending_.size() passes.
    for (size_t pass = 0, n_pending = pending_.size(); pass < n_pending; ++pass) {
        auto it = pending_.begin();
        while (it != pending_.end() && !(it->second.keypoints && it->second.depth))
            ++it;
        if (it == pending_.end())
            return std::nullopt;
        const auto [n, stem] = it->first;
        pending_.erase(it);
        if (last_ && n <= *last_) {
            ++counts_.out_of_order;
            notes.push_back("frame " + stem + ": completed after frame " + std::to_string(*last_) + ": not used");
            continue;
        }
        last_ = n;
        LiveFrame f{stem, dir_ + "/keypoints/" + stem + kKeypointsSuffix, dir_ + "/depth/" + stem + ".png", 0};
        f.capture_ns = monotonic_mtime(f.depth);
        return f;
    }
    return std::nullopt;
}

std::optional<LiveFrame> LiveFolder::next(int wait_ms, std::vector<std::string>& notes) {
    if (auto f = ready(notes))
        return f;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, wait_ms) > 0)
        read_events(notes);
    expire(clock_ns(CLOCK_MONOTONIC), notes);
    return ready(notes);
}

ReplaySource live_source(const perception::Session& meta, std::shared_ptr<const std::vector<LiveFrame>> frames) {
    ReplaySource src;
    src.session = meta;
    src.pictured = "none: a live folder does not record the robot's pose";
    const perception::PoseModel model = meta.model;
    src.frame = [frames, model](size_t k, ReplayFrameIn& f) {
        const LiveFrame& lf = frames->at(k);
        f.t = double(lf.capture_ns) * 1e-9;
        f.keypoints = perception::read_openpose(lf.keypoints, model);
        f.depth = perception::load_depth_png(lf.depth);
        f.color.release();
        f.color_path.clear();
        f.truth.reset();
        f.pictured_q.clear();
    };
    return src;
}

}  // namespace ssm::pipeline
