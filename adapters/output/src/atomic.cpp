// The output module.
// Implements: REQ-OUT-001, REQ-OUT-002, REQ-OUT-003
// SPDX-License-Identifier: Apache-2.0
#include "ssm/output/atomic.hpp"

#include <fstream>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <system_error>

namespace ssm::output {
namespace fs = std::filesystem;

namespace {

std::string sys(const std::string& what) { return what + " (" + std::strerror(errno) + ")"; }

// Unique beside the target: the process id, a counter and the clock.
std::string unique_suffix() {
    static std::atomic<unsigned> counter{0};
    const auto ns = std::chrono::steady_clock::now().time_since_epoch().count();
    return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
           std::to_string(ns % 1000000007);
}

void fsync_dir(const fs::path& dir) {
    const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d >= 0) {
        (void)::fsync(d);  // best effort: the rename is already atomic
        ::close(d);
    }
}

// `inner` is `outer` or lies inside it (both made absolute and normal).
bool within(const fs::path& inner, const fs::path& outer) {
    std::error_code ec;
    const fs::path a = fs::weakly_canonical(fs::absolute(inner), ec);
    const fs::path b = fs::weakly_canonical(fs::absolute(outer), ec);
    auto ia = a.begin();
    for (auto ib = b.begin(); ib != b.end(); ++ib, ++ia) {
        if (ib->empty())
            continue;  // a trailing separator
        if (ia == a.end() || *ia != *ib)
            return false;
    }
    return true;
}

}  // namespace

AtomicFile::AtomicFile(std::string target, bool hidden) : target_(std::move(target)) {
    if (target_.empty() || target_ == "-")
        throw OutputError("'" + target_ + "': not a file name to write");
    std::error_code ec;
    if (fs::is_directory(target_, ec))
        throw OutputError(target_ + ": is a directory");
    const fs::path t(target_);
    tmp_ = hidden ? (t.parent_path() / ("." + t.filename().string() + unique_suffix())).string()
                  : target_ + unique_suffix();
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0)
        throw OutputError(sys(target_ + ": cannot create " + tmp_));
}

AtomicFile::~AtomicFile() {
    if (!done_) {
        if (fd_ >= 0)
            ::close(fd_);
        ::unlink(tmp_.c_str());
    }
}

void AtomicFile::write(const std::string& data) {
    size_t off = 0;
    while (off < data.size()) {
        const ssize_t n = ::write(fd_, data.data() + off, data.size() - off);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw OutputError(sys(target_ + ": write failed"));
        }
        off += size_t(n);
    }
}

void AtomicFile::set_mtime_ns(int64_t ns) {
    const timespec t{time_t(ns / 1000000000), long(ns % 1000000000)};
    const timespec times[2] = {t, t};  // access, modification
    if (ns < 0 || ::futimens(fd_, times) != 0)
        throw OutputError(sys(target_ + ": cannot set the modification time"));
}

void AtomicFile::commit() {
    if (::fsync(fd_) != 0)
        throw OutputError(sys(target_ + ": fsync failed"));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0)
        throw OutputError(sys(target_ + ": close failed"));
    if (::rename(tmp_.c_str(), target_.c_str()) != 0)
        throw OutputError(sys(target_ + ": cannot rename " + tmp_ + " into place"));
    done_ = true;
    fsync_dir(fs::path(target_).parent_path());
}

void write_file(const std::string& target, const std::string& data) {
    AtomicFile f(target);
    f.write(data);
    f.commit();
}

AtomicDir::AtomicDir(std::string target, bool force, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
    if (target_.empty() || target_ == "-")
        throw OutputError("'" + target_.string() + "': not a folder name to write");
    std::error_code ec;
    const fs::path cwd = fs::current_path(ec);
    if (within(cwd, target_))
        throw OutputError(target_.string() + ": is the current directory or holds it; refused even with --force");
    for (const auto& in : inputs)
        if (!in.empty() && within(in, target_))
            throw OutputError(target_.string() + ": holds the input " + in + "; refused even with --force");
    if (fs::exists(fs::symlink_status(target_, ec))) {
        const bool empty_dir = fs::is_directory(target_, ec) && fs::is_empty(target_, ec);
        if (!empty_dir && !force)
            throw OutputError(target_.string() + ": exists and is not an empty folder (use --force to replace it)");
        if (!fs::is_directory(fs::symlink_status(target_, ec)))
            throw OutputError(target_.string() + ": exists and is not a folder; not replaced");
    }
    tmp_ = fs::path(target_.string() + unique_suffix());
    if (!fs::create_directories(tmp_, ec) || ec)
        throw OutputError(target_.string() + ": cannot create " + tmp_.string() + " (" + ec.message() + ")");
}

AtomicDir::~AtomicDir() {
    if (!done_) {
        std::error_code ec;
        fs::remove_all(tmp_, ec);
    }
}

void AtomicDir::commit() {
    std::error_code ec;
    if (fs::exists(fs::symlink_status(target_, ec))) {
        // Swap the new folder with the old one in one step, then remove the old.
        if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0)
            throw OutputError(sys(target_.string() + ": cannot exchange it with " + tmp_.string()));
        done_ = true;
        fs::remove_all(tmp_, ec);  // now the old contents
    } else {
        if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0)
            throw OutputError(sys(target_.string() + ": cannot rename " + tmp_.string() + " into place"));
        done_ = true;
    }
    fsync_dir(target_.parent_path());
}

void write_in_dir(const std::filesystem::path& file, const std::string& text) {
    std::ofstream o(file);
    if (!o)
        throw std::runtime_error(file.string() + ": cannot write");
    o << text;
    if (!o)
        throw std::runtime_error(file.string() + ": write failed");
}

void check_written(std::ostream& out, const std::string& what) {
    out.flush();
    if (!out)
        throw OutputError(what + ": write failed (disk full, or the reader went away)");
}

}  // namespace ssm::output
