// libFuzzer target: the strict JSON reader on arbitrary text, against an
// independent check (nlohmann's SAX interface with its own key sets and depth).
// Invariants: accepted text is valid JSON without duplicate keys and at most
// 64 levels deep, and parses to the same value as the plain parser; a
// duplicate or over-deep input is refused with that reason; every message is
// "FILE: POINTER: VALUE: REASON", valid UTF-8 text without library tags; in
// an accepted object every value shows as one line of UTF-8, and a string
// member read as a name is either text (no control character, checked here
// independently of the reader) or refused, never both.
// Verifies: REQ-INP-001, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "ssm/json/strict.hpp"
#include "text_check.hpp"

#define FUZZ_CHECK(c) do { if (!(c)) { std::fprintf(stderr, "invariant failed: %s\n", #c); std::abort(); } } while (0)

namespace {
using nlohmann::json;

// Independent: duplicate keys and depth by SAX events.
struct Check : json::json_sax_t {
    std::vector<std::set<std::string>> keys;
    size_t depth = 0, max_depth = 0;
    bool dup = false;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override {
        keys.emplace_back();
        max_depth = std::max(max_depth, ++depth);
        return true;
    }
    bool key(string_t& k) override {
        dup = dup || !keys.back().insert(k).second;
        return true;
    }
    bool end_object() override {
        keys.pop_back();
        --depth;
        return true;
    }
    bool start_array(std::size_t) override {
        max_depth = std::max(max_depth, ++depth);
        return true;
    }
    bool end_array() override {
        --depth;
        return true;
    }
    bool parse_error(std::size_t, const std::string&, const json::exception&) override { return false; }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    Check c;
    const bool valid = json::sax_parse(text, &c);  // strict: the whole input
    try {
        const json v = ssm::json::parse(text, "fuzz.json");
        FUZZ_CHECK(valid);
        FUZZ_CHECK(!c.dup);
        FUZZ_CHECK(c.max_depth <= 64);
        FUZZ_CHECK(v == json::parse(text));
        if (v.is_object()) {
            ssm::json::Obj o("fuzz.json", v, "");
            for (const auto& [key, member] : v.items()) {
                FUZZ_CHECK(ssm_fuzz::utf8_text(ssm::json::show(member)));
                if (!member.is_string()) continue;
                try {
                    FUZZ_CHECK(ssm_fuzz::utf8_text(o.string(key)));
                } catch (const ssm::json::InputError& e) {
                    FUZZ_CHECK(ssm_fuzz::utf8_text(e.what()));
                    FUZZ_CHECK(!ssm_fuzz::utf8_text(member.get<std::string>()));
                }
            }
        }
    } catch (const ssm::json::InputError& e) {
        const std::string msg = e.what();
        FUZZ_CHECK(msg.rfind("fuzz.json: /", 0) == 0);
        // No library tag before the library's text (the input itself may hold the words).
        const std::string& why = e.reason();
        FUZZ_CHECK(why.rfind("[json.exception", 0) != 0);
        FUZZ_CHECK(why.rfind("not valid JSON: [json.exception", 0) != 0);
        FUZZ_CHECK(why.rfind("number out of range: [json.exception", 0) != 0);
        FUZZ_CHECK(ssm_fuzz::utf8_text(msg));
        // The events before a syntax error still reach the independent check.
        if (e.reason() == "duplicate key") FUZZ_CHECK(c.dup);
        if (e.reason().rfind("nested deeper than", 0) == 0) FUZZ_CHECK(c.max_depth > 64);
        // Valid, shallow enough and without duplicates: never refused.
        FUZZ_CHECK(!(valid && !c.dup && c.max_depth <= 64));
    }
    return 0;
}
