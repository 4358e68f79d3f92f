// The strict reader for every JSON input of the adapters and the command
// (spec/inputs.md). Outside the certified boundary; throws InputError.
// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ssm::json {

using nlohmann::json;

// "FILE: POINTER: VALUE: REASON", the one error style of every reader.
class InputError : public std::runtime_error {
public:
    InputError(const std::string& file, const std::string& pointer, const std::string& value,
               const std::string& reason);
    const std::string& file() const { return file_; }
    const std::string& pointer() const { return pointer_; }
    const std::string& value() const { return value_; }
    const std::string& reason() const { return reason_; }

private:
    std::string file_, pointer_, value_, reason_;
};

struct Limits {
    std::size_t max_bytes = 16u << 20;  // 16 MiB: far above any cell, session or keypoint file
    int max_depth = 64;                 // nesting of objects and arrays
};

// A regular file's whole contents, at most `max_bytes`. Refuses, naming the
// file: a missing or unreadable file, a directory, a FIFO, a device or socket
// (checked on the open descriptor before any read, so /dev/zero or a FIFO
// without a writer never blocks or fills memory), and a larger file.
std::string read_file(const std::string& path, std::size_t max_bytes = Limits{}.max_bytes);

// Parses `text` (named `source` in errors) strictly: valid JSON only, a
// duplicate key at any depth refused with its pointer, nesting deeper than
// max_depth refused before it is built, input longer than max_bytes refused.
// `whole` names the whole input in errors: "(input)", or "(file)" for a file's text.
json parse(const std::string& text, const std::string& source, const Limits& lim = Limits{},
           const char* whole = "(input)");

// read_file + parse.
json parse_file(const std::string& path, const Limits& lim = Limits{});

// A value shortened for an error message (at most 60 characters).
std::string show(const json& v);
std::string escape_pointer(const std::string& key);
// The length (1 to 4) of the well-formed UTF-8 sequence that starts at
// text[i], or 0 when none does (a continuation byte, an overlong form, a
// surrogate, a code point above U+10FFFF, a sequence cut by the end).
std::size_t utf8_length(const std::string& text, std::size_t i);
// Well-formed UTF-8 without a control character (below 0x20, or 0x7F): a
// name that can be quoted in a message as it is.
bool is_text(const std::string& s);
// Raw text (a CSV cell, a token or name of a text format, a command-line
// value) for an error message: a byte below 0x20, 0x7F and each byte outside
// a well-formed UTF-8 sequence as \xNN, and at most 60 bytes (cut before a
// whole character, then "..."), so a message stays one line of UTF-8 text
// (spec/inputs.md rule 7).
std::string show_text(const std::string& raw);
// Text for HTML, SVG or XML, in an element or a quoted attribute: & < > " and '
// as entity references. The one such escape (the replay page and plots, the
// JUnit report); a name or path there is text already (REQ-INP-006).
std::string xml_text(const std::string& text);

// A JSON object read strictly: typed accessors, and finish() refuses every key
// that was not read (REQ-INP-002).
class Obj {
public:
    Obj(const std::string& file, const json& j, std::string ptr);
    std::string at(const std::string& key) const { return ptr_ + "/" + escape_pointer(key); }
    bool has(const std::string& key) const { return j_.contains(key); }
    const json& get(const std::string& key);
    double number(const std::string& key);  // finite
    double number_or(const std::string& key, double def) { return has(key) ? number(key) : def; }
    std::optional<double> opt_number(const std::string& key);
    // An integer in [lo, hi]: 2.9 or 2.0e0 written as a fraction is refused, never truncated.
    int64_t integer(const std::string& key, int64_t lo, int64_t hi);
    int64_t integer_or(const std::string& key, int64_t lo, int64_t hi, int64_t def) {
        return has(key) ? integer(key, lo, hi) : def;
    }
    bool boolean(const std::string& key);
    bool boolean_or(const std::string& key, bool def) { return has(key) ? boolean(key) : def; }
    // A name, path or choice: a string that is text (is_text: no control
    // character), since the program quotes it in messages and tables.
    std::string string(const std::string& key);
    std::string string_or(const std::string& key, const std::string& def) { return has(key) ? string(key) : def; }
    // Free text (a description): any string, line breaks allowed; never quoted raw.
    std::string prose(const std::string& key);
    std::string choice(const std::string& key, const std::vector<std::string>& options, const std::string& def);
    Obj object(const std::string& key) { return Obj(file_, get(key), at(key)); }
    const json& array(const std::string& key);
    void mark(const std::string& key) { used_.insert(key); }
    // Refuses any key that was not read.
    void finish() const;
    [[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& why) const;
    [[noreturn]] void fail_here(const std::string& value, const std::string& why) const;
    const std::string& ptr() const { return ptr_; }
    const std::string& file() const { return file_; }
    const json& raw() const { return j_; }

private:
    std::string file_;
    const json& j_;
    std::string ptr_;
    std::set<std::string> used_;
};

// An element of an array as an integer in [lo, hi] / a finite number.
int64_t integer_at(const std::string& file, const std::string& ptr, const json& v, int64_t lo, int64_t hi);
double number_at(const std::string& file, const std::string& ptr, const json& v);

// A number written as text in the other formats (CSV cells, camera files, URDF
// collision sizes, mesh vertices, command-line values; spec/inputs.md): the whole of `text`
// is a decimal, [+-]? (D+ [. D*] | . D+) ([eE] [+-]? D+) with D a digit 0-9,
// and its value is a normal or zero binary64. Anything else gives nullopt:
// white space, a hexadecimal number, inf, nan, a trailing character ("1abc",
// "2e"), and a value that overflows or underflows. The one reader of such text.
// Implements: REQ-INP-005
std::optional<double> decimal(const std::string& text);
// The cells of a CSV line (the joint-log and calibration-pairs tables): the
// text between its commas, white space and a carriage return around each
// trimmed; a line ending in a comma has a last, empty cell (never dropped).
std::vector<std::string> csv_cells(const std::string& line);

}  // namespace ssm::json
