// The strict reader: duplicates, nesting, sizes, special files, types, messages.
// Verifies: REQ-INP-001, REQ-INP-002, REQ-INP-003, REQ-INP-004, REQ-INP-005, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>
#include <utility>

#include "ssm/json/strict.hpp"

namespace fs = std::filesystem;
using ssm::json::InputError;

namespace {
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string::npos, std::string(e.what()).find("[json.exception")) << e.what();
        return e.what();
    }
    return "(no error)";
}
std::string parse_error(const std::string& text, const ssm::json::Limits& lim = {}) {
    return error_of([&] { (void)ssm::json::parse(text, "in.json", lim); });
}
fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("ssm_test_strict_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d / name;
}
}  // namespace

TEST(StrictJson, DuplicateKeysAreRefusedAtEveryDepthWithTheirPointer) {
    EXPECT_EQ("in.json: /a: \"a\": duplicate key", parse_error(R"({"a":1,"a":2})"));
    EXPECT_EQ("in.json: /persons/0/keypoints/r_wrist: \"r_wrist\": duplicate key",
              parse_error(R"({"persons":[{"keypoints":{"r_wrist":[1,2,3],"r_wrist":[4,5,6]}}]})"));
    EXPECT_EQ("in.json: /x/2/y: \"y\": duplicate key", parse_error(R"({"x":[1,{"y":1},{"y":1,"y":1}]})"));
    EXPECT_EQ("in.json: /x/1/0/k: \"k\": duplicate key", parse_error(R"({"x":[[1],[{"k":1,"k":2}]]})"));
    // A pointer escapes / and ~.
    EXPECT_EQ("in.json: /a~1b~0: \"a/b~\": duplicate key", parse_error(R"({"a/b~":1,"a/b~":2})"));
    // A control character of a key is shown as \xNN in the pointer, so the message
    // stays one line (found by fuzz_strict_json: a key holding \n, then a duplicate).
    EXPECT_EQ("in.json: /x\\x0ay\\x1f\\x7f/a: \"a\": duplicate key",
              parse_error("{\"x\\ny\\u001f\x7f\":{\"a\":1,\"a\":2}}"));
    // The same key in sibling objects is no duplicate.
    EXPECT_NO_THROW((void)ssm::json::parse(R"({"p":[{"a":1},{"a":2}],"q":{"a":3}})", "in.json"));
    // A long value is shortened before a whole character, never inside a
    // multi-byte one (found by fuzz_strict_json: the cut left \xdb without its
    // second byte, so the message was no valid UTF-8). Byte 57 of the shown
    // key falls inside its first two-byte letter.
    const std::string key = std::string(55, 'a') + "\xc3\xa9\xc3\xa9\xc3\xa9";
    const std::string m = parse_error("{\"" + key + "\":1,\"" + key + "\":2}");
    EXPECT_NE(std::string::npos, m.find(": \"" + std::string(55, 'a') + "...: duplicate key")) << m;
    for (size_t i = 0; i < m.size(); ++i) {  // no lead byte without its continuation byte
        if ((static_cast<unsigned char>(m[i]) & 0xE0u) == 0xC0u) {
            EXPECT_TRUE(i + 1 < m.size() && (static_cast<unsigned char>(m[i + 1]) & 0xC0u) == 0x80u) << i << ": " << m;
        }
    }
}

TEST(StrictJson, NestingIsBoundedBeforeAnythingIsBuilt) {
    const std::string deep = std::string(200000, '[') + std::string(200000, ']');
    EXPECT_EQ("in.json: /0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/"
              "0/0/0/0/0/0/0/0/0/0/0/0: (nesting): nested deeper than 64 levels",
              parse_error(deep));
    const std::string objs = [] {
        std::string s;
        for (int k = 0; k < 50000; ++k) s += "{\"a\":";
        s += "1";
        for (int k = 0; k < 50000; ++k) s += "}";
        return s;
    }();
    EXPECT_NE(std::string::npos, parse_error(objs).find("nested deeper than 64 levels"));
    EXPECT_NE(std::string::npos, parse_error("[[[1]]]", {1u << 20, 2}).find("/0/0: (nesting): nested deeper than 2 levels"));
    EXPECT_NO_THROW((void)ssm::json::parse("[[1]]", "in.json", {1u << 20, 2}));
}

TEST(StrictJson, SizeSyntaxAndNumbers) {
    EXPECT_EQ("in.json: /: (input): larger than 10 bytes", parse_error("[1,2,3,4,5,6]", {10, 64}));
    EXPECT_NE(std::string::npos, parse_error("{\"a\":1,}").find("in.json: /: (input): not valid JSON: parse error"));
    EXPECT_NE(std::string::npos, parse_error("[NaN]").find("not valid JSON"));
    EXPECT_NE(std::string::npos, parse_error("[1e400]").find("number out of range"));
    EXPECT_NE(std::string::npos, parse_error("").find("not valid JSON"));
    EXPECT_NE(std::string::npos, parse_error("{} {}").find("not valid JSON"));
}

TEST(StrictJson, SpecialFilesAreRefusedAtOnceNamingWhatTheyAre) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ("/dev/zero: /: (file): is a character device, not a regular file",
              error_of([] { (void)ssm::json::read_file("/dev/zero"); }));
    EXPECT_NE(std::string::npos, error_of([] { (void)ssm::json::parse_file("/dev/urandom"); }).find("character device"));
    const fs::path fifo = scratch("fifo");
    fs::remove(fifo);
    ASSERT_EQ(0, ::mkfifo(fifo.c_str(), 0600));
    EXPECT_EQ(fifo.string() + ": /: (file): is a FIFO, not a regular file",
              error_of([&] { (void)ssm::json::read_file(fifo.string()); }));
    const fs::path dir = scratch("dir");
    fs::create_directories(dir);
    EXPECT_EQ(dir.string() + ": /: (file): is a directory, not a regular file",
              error_of([&] { (void)ssm::json::read_file(dir.string()); }));
    EXPECT_NE(std::string::npos,
              error_of([] { (void)ssm::json::read_file("/nonexistent/x.json"); }).find("cannot open file (No such file or directory)"));
    const fs::path big = scratch("big.json");
    std::ofstream(big) << std::string(2000, ' ') << "[]";
    EXPECT_NE(std::string::npos, error_of([&] { (void)ssm::json::read_file(big.string(), 1000); }).find("larger than 1000 bytes (2002)"));
    EXPECT_EQ(std::string(2000, ' ') + "[]", ssm::json::read_file(big.string(), 2002));
    // Through a symbolic link the target's type counts.
    const fs::path link = scratch("zero.json");
    fs::remove(link);
    fs::create_symlink("/dev/zero", link);
    EXPECT_NE(std::string::npos, error_of([&] { (void)ssm::json::parse_file(link.string()); }).find("character device"));
    // A file name that is not text is refused before it is opened, shown escaped, so the
    // message stays one line of UTF-8 (it would name the file in every later message too).
    const fs::path odd = scratch("cell\xff\n.json");
    std::ofstream(odd) << "{}";
    EXPECT_EQ(fifo.parent_path().string() + "/cell\\xff\\x0a.json: /: (file): the file name is not text (UTF-8 "
                                            "without control characters)",
              error_of([&] { (void)ssm::json::read_file(odd.string()); }));
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
    fs::remove_all(fifo.parent_path());
}

// A string read as a name, path or choice is text; a description may be any string.
TEST(StrictJson, NamesAreTextAndOnlyProseTakesControlCharacters) {
    const auto j = ssm::json::parse(R"({"a":"x\ny","b":"x\u007f","c":"caf\u00e9","d":"line 1\nline 2","n":1})", "in.json");
    ssm::json::Obj o("in.json", j, "");
    EXPECT_EQ("in.json: /a: \"x\\ny\": must be text without control characters (a name, a path or a choice)",
              error_of([&] { o.string("a"); }));
    EXPECT_EQ("in.json: /b: \"x\\u007f\": must be text without control characters (a name, a path or a choice)",
              error_of([&] { o.string("b"); }));
    EXPECT_EQ("caf\xc3\xa9", o.string("c"));
    EXPECT_EQ("line 1\nline 2", o.prose("d"));
    EXPECT_EQ("in.json: /n: 1: must be a string", error_of([&] { o.prose("n"); }));
}

TEST(StrictJson, ObjRefusesUnknownKeysWrongTypesAndFractions) {
    const auto j = ssm::json::parse(R"({"n":2,"f":2.9,"e":2.0,"s":"x","b":true,"o":{"k":1},"extra":[1]})", "in.json");
    ssm::json::Obj o("in.json", j, "");
    EXPECT_EQ(2, o.integer("n", 0, 10));
    EXPECT_EQ("in.json: /f: 2.9: must be an integer (no fraction or exponent)", error_of([&] { o.integer("f", 0, 10); }));
    EXPECT_EQ("in.json: /e: 2.0: must be an integer (no fraction or exponent)", error_of([&] { o.integer("e", 0, 10); }));
    EXPECT_EQ("in.json: /n: 2: must be an integer in [3, 10]", error_of([&] { o.integer("n", 3, 10); }));
    EXPECT_EQ("in.json: /s: \"x\": must be a number", error_of([&] { o.number("s"); }));
    EXPECT_EQ("in.json: /n: 2: must be a string", error_of([&] { o.string("n"); }));
    EXPECT_EQ("in.json: /s: \"x\": must be true or false", error_of([&] { o.boolean("s"); }));
    EXPECT_TRUE(o.boolean("b"));
    EXPECT_EQ("in.json: /missing: (absent): required key missing", error_of([&] { o.number("missing"); }));
    ssm::json::Obj inner = o.object("o");
    EXPECT_EQ("in.json: /o/k: 1: unknown key", error_of([&] { inner.finish(); }));
    (void)inner.integer("k", 0, 1);
    EXPECT_NO_THROW(inner.finish());
    EXPECT_EQ("in.json: /extra: [1]: unknown key", error_of([&] { o.finish(); }));
    EXPECT_EQ("in.json: /: [1]: must be an object",
              error_of([] { ssm::json::Obj("in.json", ssm::json::json::array({1}), ""); }));
}

// The one reader of numbers written as text (CSV cells, camera files, URDF
// collision sizes, mesh vertices, option values): the whole text a decimal, its value a normal
// or zero binary64; nothing else is a number.
// Verifies: REQ-INP-005
TEST(StrictJson, ADecimalInTextIsTheWholeTextAndNothingElse) {
    using ssm::json::decimal;
    const std::pair<const char*, double> good[] = {{"1", 1.0},       {"-1", -1.0},     {"+1", 1.0},   {"1.", 1.0},
                                                    {".5", 0.5},      {"0.25", 0.25},   {"1e3", 1e3},  {"1E-3", 1e-3},
                                                    {"-2.5e+2", -250}, {"00012", 12.0}, {"0e-400", 0.0}};
    for (const auto& [text, want] : good) {
        ASSERT_TRUE(decimal(text).has_value()) << text;
        EXPECT_EQ(want, *decimal(text)) << text;
    }
    EXPECT_TRUE(std::signbit(*decimal("-0")));
    for (const char* bad : {"", " 1", "1 ", "1abc", "2e", "1e", "1e+", ".", "+", "-", "--1", "+-1", "1..2", "1.2.3",
                            "1,5", "1e1.5", "0x10", "0x1p-3", "inf", "-inf", "nan", "infinity", "1e309", "-1e309",
                            "1e-400", "4e-320", "1\n", "\t1", "1_000", "\xd9\xa1"})
        EXPECT_FALSE(decimal(bad).has_value()) << "'" << bad << "'";
}

// Raw text quoted in a message (CSV cells, tokens and names of the text
// formats, option values): control characters and bytes outside well-formed
// UTF-8 as \xNN, at most 60 bytes cut before a whole character, so that a
// message stays one line of UTF-8 text (spec/inputs.md rule 7).
TEST(StrictJson, RawTextInAMessageIsOneLineOfUtf8) {
    using ssm::json::show_text;
    EXPECT_EQ("1abc", show_text("1abc"));
    EXPECT_EQ("", show_text(""));
    EXPECT_EQ("a\\x0ab", show_text("a\nb"));
    EXPECT_EQ("\\x0d\\x00\\x7f", show_text(std::string("\r\0\x7f", 3)));
    EXPECT_EQ("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82", show_text("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82"));
    // Not well-formed: a stray continuation byte, an overlong form, a
    // surrogate, beyond U+10FFFF, a sequence cut by the end.
    EXPECT_EQ("\\x80", show_text("\x80"));
    EXPECT_EQ("\\xc0\\x80", show_text("\xc0\x80"));
    EXPECT_EQ("\\xed\\xa0\\x80", show_text("\xed\xa0\x80"));
    EXPECT_EQ("\\xf4\\x90\\x80\\x80", show_text("\xf4\x90\x80\x80"));
    EXPECT_EQ("x\\xe2\\x82", show_text("x\xe2\x82"));
    // 60 bytes are shown whole; more are cut to at most 57 and "...", never
    // inside a character or an escape.
    EXPECT_EQ(std::string(60, 'a'), show_text(std::string(60, 'a')));
    EXPECT_EQ(std::string(57, 'a') + "...", show_text(std::string(61, 'a')));
    EXPECT_EQ(std::string(56, 'a') + "...", show_text(std::string(56, 'a') + "\xc3\xa9" + std::string(9, 'b')));
    EXPECT_EQ(std::string(55, 'a') + "...", show_text(std::string(55, 'a') + "\n" + std::string(9, 'b')));
    EXPECT_EQ(std::string(57, 'a') + "...", show_text(std::string(size_t(1) << 24, 'a')));
    EXPECT_TRUE(ssm::json::is_text("caf\xc3\xa9 LShoulderPitch"));
    for (const char* bad : {"a\tb", "a\nb", "\x7f", "\xff", "\xc3", "\xed\xa0\x80"})
        EXPECT_FALSE(ssm::json::is_text(bad)) << show_text(bad);
}

// A CSV line's cells: the text between commas, trimmed; a trailing comma is
// a last, empty cell, never dropped.
TEST(StrictJson, CsvCellsKeepATrailingEmptyCell) {
    using ssm::json::csv_cells;
    using V = std::vector<std::string>;
    EXPECT_EQ(V({"1", "2", "3"}), csv_cells(" 1 ,2,  3\r"));
    EXPECT_EQ(V({"1", "2", ""}), csv_cells("1,2,"));
    EXPECT_EQ(V({"1", "", "3"}), csv_cells("1,,3"));
    EXPECT_EQ(V({""}), csv_cells(""));
    EXPECT_EQ(V({"", ""}), csv_cells(","));
    EXPECT_EQ(V({"a b"}), csv_cells(" a b "));
}
