// The output module: whole or not at all, never over what it must not replace.
// Verifies: REQ-OUT-001, REQ-OUT-002, REQ-OUT-003
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ssm/output/atomic.hpp"

namespace fs = std::filesystem;
using ssm::output::AtomicDir;
using ssm::output::AtomicFile;
using ssm::output::OutputError;

namespace {
fs::path scratch() {
    const fs::path d = fs::temp_directory_path() / ("ssm_test_output_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}
std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}
// Entries of a folder other than the ones named.
size_t leftovers(const fs::path& dir, const std::set<std::string>& keep) {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += keep.count(e.path().filename().string()) ? 0 : 1;
    return n;
}
}  // namespace

TEST(Output, FileIsReplacedWholeOrNotAtAll) {
    const fs::path d = scratch() / "file";
    fs::create_directories(d);
    const fs::path t = d / "out.json";
    ssm::output::write_file(t.string(), "first\n");
    EXPECT_EQ("first\n", slurp(t));
    ssm::output::write_file(t.string(), "second\n");
    EXPECT_EQ("second\n", slurp(t));
    {
        AtomicFile f(t.string());
        f.write("half of a third");
        // destroyed without commit: an error in the middle of the work
    }
    EXPECT_EQ("second\n", slurp(t));
    EXPECT_EQ(0u, leftovers(d, {"out.json"}));
    EXPECT_THROW(AtomicFile("-"), OutputError);
    EXPECT_THROW(AtomicFile(d.string()), OutputError);  // a folder is no file to write
    EXPECT_THROW(AtomicFile((d / "no" / "such" / "dir.json").string()), OutputError);
    fs::remove_all(d);
}

TEST(Output, AFailingWriteKeepsThePreviousFile) {
    const fs::path d = scratch() / "full";
    fs::create_directories(d);
    const fs::path t = d / "big.txt";
    ssm::output::write_file(t.string(), "old\n");
    // A file size limit makes write(2) fail with EFBIG, as a full disk fails it.
    struct rlimit old {};
    ASSERT_EQ(0, ::getrlimit(RLIMIT_FSIZE, &old));
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = old;
    lim.rlim_cur = 4096;
    ASSERT_EQ(0, ::setrlimit(RLIMIT_FSIZE, &lim));
    std::string what;
    try {
        ssm::output::write_file(t.string(), std::string(100000, 'x'));
    } catch (const OutputError& e) {
        what = e.what();
    }
    ASSERT_EQ(0, ::setrlimit(RLIMIT_FSIZE, &old));
    EXPECT_NE(std::string::npos, what.find("big.txt: write failed (File too large)")) << what;
    EXPECT_EQ("old\n", slurp(t));
    EXPECT_EQ(0u, leftovers(d, {"big.txt"}));
    fs::remove_all(d);
}

TEST(Output, FolderIsReplacedOnlyWithForceAndNeverOverItsInputs) {
    const fs::path base = scratch() / "dirs";
    fs::remove_all(base);
    fs::create_directories(base);
    const fs::path t = base / "replay";
    {
        AtomicDir a(t.string(), false);
        std::ofstream(a.tmp() / "a.txt") << "1";
        a.commit();
    }
    EXPECT_EQ("1", slurp(t / "a.txt"));
    EXPECT_THROW(AtomicDir(t.string(), false), OutputError);  // not empty, no --force
    {
        AtomicDir a(t.string(), true);
        std::ofstream(a.tmp() / "b.txt") << "2";
        a.commit();
    }
    EXPECT_FALSE(fs::exists(t / "a.txt"));  // replaced whole
    EXPECT_EQ("2", slurp(t / "b.txt"));
    {
        AtomicDir a(t.string(), true);
        std::ofstream(a.tmp() / "c.txt") << "3";
        // no commit: the previous folder stays
    }
    EXPECT_EQ("2", slurp(t / "b.txt"));
    EXPECT_EQ(0u, leftovers(base, {"replay"}));
    // Even with --force: never a folder holding an input, never the current directory.
    fs::create_directories(t / "session");
    try {
        AtomicDir a(t.string(), true, {(t / "session").string()});
        ADD_FAILURE() << "replaced a folder holding the input";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string::npos, std::string(e.what()).find("holds the input")) << e.what();
    }
    EXPECT_TRUE(fs::exists(t / "session"));
    const fs::path cwd = fs::current_path();
    fs::current_path(t);
    EXPECT_THROW(AtomicDir(t.string(), true), OutputError);
    EXPECT_THROW(AtomicDir(".", true), OutputError);
    EXPECT_THROW(AtomicDir(base.string(), true), OutputError);  // a parent of the current directory
    fs::current_path(cwd);
    EXPECT_TRUE(fs::exists(t / "b.txt"));
    // A file where the folder should go is not replaced.
    std::ofstream(base / "plain") << "x";
    EXPECT_THROW(AtomicDir((base / "plain").string(), true), OutputError);
    EXPECT_EQ("x", slurp(base / "plain"));
    // An existing empty folder is filled without --force.
    fs::create_directories(base / "empty");
    {
        AtomicDir a((base / "empty").string(), false);
        std::ofstream(a.tmp() / "d.txt") << "4";
        a.commit();
    }
    EXPECT_EQ("4", slurp(base / "empty" / "d.txt"));
    fs::remove_all(base);
}

TEST(Output, AFailedStreamIsAnError) {
    std::ostringstream ok;
    ok << "fine";
    EXPECT_NO_THROW(ssm::output::check_written(ok, "standard output"));
    std::ofstream full("/dev/full");
    ASSERT_TRUE(full.is_open());
    full << std::string(1 << 16, 'x');
    EXPECT_THROW(ssm::output::check_written(full, "standard output"), OutputError);
}

// A hidden temporary (a live folder's files, REQ-CHN-014): while it is being
// written the folder holds only a dot-file, and the target arrives with the
// modification time set before the commit; a negative time is refused and
// the target is not written.
TEST(Output, HiddenTemporaryAndModificationTime) {
    const fs::path d = scratch() / "hidden";
    fs::create_directories(d);
    const std::string target = (d / "000003.png").string();
    {
        AtomicFile f(target, true);
        f.write("bytes");
        ASSERT_EQ(1, std::distance(fs::directory_iterator(d), fs::directory_iterator()));
        const std::string tmp = fs::directory_iterator(d)->path().filename().string();
        EXPECT_EQ(0u, tmp.rfind(".000003.png.tmp-", 0)) << tmp;
        f.set_mtime_ns(int64_t(1600000000) * 1000000000 + 5);
        f.commit();
    }
    EXPECT_EQ("bytes", slurp(target));
    struct stat st {};
    ASSERT_EQ(0, ::stat(target.c_str(), &st));
    EXPECT_EQ(int64_t(1600000000) * 1000000000 + 5, int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec);
    {
        AtomicFile g((d / "000004.png").string(), true);
        EXPECT_THROW(g.set_mtime_ns(-1), OutputError);
    }
    EXPECT_EQ(0u, leftovers(d, {"000003.png"}));
    fs::remove_all(d);
}
