// The one output module: files and folders written whole or not at all
// (spec/outputs.md). Outside the certified boundary; throws OutputError.
// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ssm::output {

class OutputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A file written under a unique temporary name beside its target and moved
// into place by commit(): every write, the fsync and the close are checked,
// then rename(2). Destroyed without commit() (an error, an exception), it
// removes the temporary and the target keeps its previous contents. With
// `hidden` the temporary's name starts with a dot (DIR/.NAME.tmp-...), so a
// reader of the folder that skips hidden files never takes it (a live folder,
// REQ-CHN-014).
class AtomicFile {
public:
    explicit AtomicFile(std::string target, bool hidden = false);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    void write(const std::string& data);
    // The file's modification (and access) time, ns since the epoch on
    // CLOCK_REALTIME, set after the last write: the target has it when it
    // arrives.
    void set_mtime_ns(int64_t ns);
    void commit();
    const std::string& target() const { return target_; }

private:
    std::string target_, tmp_;
    int fd_ = -1;
    bool done_ = false;
};

// write_file(path, data): AtomicFile in one call.
void write_file(const std::string& target, const std::string& data);

// A folder built under a unique temporary name beside its target and moved
// into place by commit() (an atomic exchange with an existing target, whose
// old contents are then removed). Refused at construction: a target that
// exists and is not an empty folder unless `force`; and, even with `force`, a
// target that is the current directory, one of `inputs` or a folder holding
// either (so `--force` never deletes what the command reads or the caller
// stands in). Destroyed without commit(), it removes the temporary folder.
class AtomicDir {
public:
    AtomicDir(std::string target, bool force, const std::vector<std::string>& inputs = {});
    ~AtomicDir();
    AtomicDir(const AtomicDir&) = delete;
    AtomicDir& operator=(const AtomicDir&) = delete;
    const std::filesystem::path& tmp() const { return tmp_; }
    void commit();

private:
    std::filesystem::path target_, tmp_;
    bool done_ = false;
};

// One file inside an AtomicDir's temporary folder, written and checked (a
// failed open or write throws naming the file); the folder's commit() is what
// makes the whole result appear at once.
void write_in_dir(const std::filesystem::path& file, const std::string& text);

// Flushes a stream the command wrote its result to (standard output) and
// throws when any write failed (a full disk, /dev/full, a closed pipe), so
// that a truncated result never ends with exit status 0.
void check_written(std::ostream& out, const std::string& what);

}  // namespace ssm::output
