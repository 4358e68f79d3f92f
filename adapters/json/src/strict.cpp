// The strict JSON reader.
// Implements: REQ-INP-001, REQ-INP-002, REQ-INP-003, REQ-INP-004, REQ-INP-006
// SPDX-License-Identifier: Apache-2.0
#include "ssm/json/strict.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace ssm::json {

InputError::InputError(const std::string& file, const std::string& pointer, const std::string& value,
                       const std::string& reason)
    : std::runtime_error(file + ": " + (pointer.empty() ? "/" : pointer) + ": " + value + ": " + reason),
      file_(file),
      pointer_(pointer.empty() ? "/" : pointer),
      value_(value),
      reason_(reason) {}

namespace {

[[noreturn]] void file_error(const std::string& path, const std::string& why) {
    throw InputError(path, "/", "(file)", why);
}

const char* kind_of(mode_t m) {
    if (S_ISDIR(m))
        return "a directory";
    if (S_ISFIFO(m))
        return "a FIFO";
    if (S_ISCHR(m))
        return "a character device";
    if (S_ISBLK(m))
        return "a block device";
    if (S_ISSOCK(m))
        return "a socket";
    return "not a regular file";
}

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0)
            ::close(fd);
    }
};

// A byte as \xNN in a message (spec/inputs.md rule 7).
std::string escaped(unsigned char c) {
    static const char* hex = "0123456789abcdef";
    return std::string("\\x") + hex[c >> 4] + hex[c & 15];
}

// The library's message without its "[json.exception.parse_error.101] " tag.
// Bytes of the input quoted by the library are shown as \xNN unless printable
// ASCII, so a message is always valid UTF-8 text.
std::string without_prefix(const std::string& what) {
    const auto at = what.find("] ");
    const std::string m =
        what.compare(0, 16, "[json.exception.") == 0 && at != std::string::npos ? what.substr(at + 2) : what;
    std::string out;
    for (unsigned char c : m)
        out += c >= 0x20 && c < 0x7F ? std::string(1, char(c)) : escaped(c);
    return out;
}

// Thrown from the parser callback; caught in parse() and turned into InputError.
struct Stop {
    std::string pointer, value, reason;
};

}  // namespace

std::string read_file(const std::string& path, std::size_t max_bytes) {
    // The name is quoted in every message about the file and in records: it must be text
    // (spec/inputs.md rule 7), shown escaped when it is not.
    if (!is_text(path))
        file_error(show_text(path), "the file name is not text (UTF-8 without control characters)");
    // O_NONBLOCK: opening a FIFO without a writer must not block; the type is
    // checked on the descriptor (no race between a stat and the open).
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
    if (f.fd < 0)
        file_error(path, std::string("cannot open file (") + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(f.fd, &st) != 0)
        file_error(path, std::string("cannot stat file (") + std::strerror(errno) + ")");
    if (!S_ISREG(st.st_mode))
        file_error(path, std::string("is ") + kind_of(st.st_mode) + ", not a regular file");
    if (st.st_size < 0 || static_cast<unsigned long long>(st.st_size) > max_bytes)
        file_error(path, "larger than " + std::to_string(max_bytes) + " bytes (" + std::to_string(st.st_size) + ")");
    std::string out;
    out.resize(static_cast<std::size_t>(st.st_size));
    std::size_t have = 0;
    char extra[4096];
    for (;;) {
        char* dst = have < out.size() ? &out[have] : extra;
        const std::size_t room = have < out.size() ? out.size() - have : sizeof extra;
        const ssize_t n = ::read(f.fd, dst, room);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            file_error(path, std::string("read error (") + std::strerror(errno) + ")");
        }
        if (n == 0)
            break;
        if (dst == extra) {  // the file grew while being read
            if (out.size() + std::size_t(n) > max_bytes)
                file_error(path, "larger than " + std::to_string(max_bytes) + " bytes");
            out.append(extra, std::size_t(n));
            have = out.size();
        } else {
            have += std::size_t(n);
        }
    }
    out.resize(have);
    return out;
}

// RFC 6901 escapes (~0, ~1), and a control character of the key shown as \xNN:
// a pointer is only ever displayed, and a key's line break or escape sequence
// must not reach a terminal or split a message into two lines (REQ-INP-001).
std::string escape_pointer(const std::string& key) {
    std::string out;
    for (char ch : key) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else if (c < 0x20 || c == 0x7F) {
            out += escaped(c);
        } else {
            out += ch;
        }
    }
    return out;
}

std::size_t utf8_length(const std::string& text, std::size_t i) {
    const auto* s = reinterpret_cast<const unsigned char*>(text.data());
    const std::size_t n = text.size();
    if (i >= n)
        return 0;
    const unsigned char c = s[i];
    std::size_t len = 0;
    unsigned min = 0;
    if (c < 0x80)
        return 1;
    if (c >= 0xC2 && c <= 0xDF)
        len = 2, min = 0x80;
    else if (c >= 0xE0 && c <= 0xEF)
        len = 3, min = 0x800;
    else if (c >= 0xF0 && c <= 0xF4)
        len = 4, min = 0x10000;
    else
        return 0;
    if (len > n - i)
        return 0;
    unsigned cp = c & (0x7Fu >> len);
    for (std::size_t k = 1; k < len; ++k) {
        if ((s[i + k] & 0xC0) != 0x80)
            return 0;
        cp = (cp << 6) | (s[i + k] & 0x3Fu);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        return 0;
    return len;
}

bool is_text(const std::string& s) {
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t len = utf8_length(s, i);
        if (len == 0 || (len == 1 && (static_cast<unsigned char>(s[i]) < 0x20 || s[i] == 0x7F)))
            return false;
        i += len;
    }
    return true;
}

std::string show_text(const std::string& raw) {
    std::vector<std::string> units;  // each a whole character or an escape
    std::size_t bytes = 0;
    for (std::size_t i = 0; i < raw.size() && bytes <= 60;) {  // no further than needed
        const unsigned char c = static_cast<unsigned char>(raw[i]);
        const std::size_t len = utf8_length(raw, i);
        if (len == 0 || (len == 1 && (c < 0x20 || c == 0x7F)))
            units.push_back(escaped(c));
        else
            units.push_back(raw.substr(i, len));
        bytes += units.back().size();
        i += len == 0 ? 1 : len;
    }
    std::string out;
    for (const std::string& u : units) {
        if (bytes > 60 && out.size() + u.size() > 57)
            return out + "...";
        out += u;
    }
    return out;
}

std::vector<std::string> csv_cells(const std::string& line) {
    std::vector<std::string> out;
    std::size_t from = 0;
    for (;;) {
        const std::size_t at = line.find(',', from);
        const std::string cell = line.substr(from, at == std::string::npos ? std::string::npos : at - from);
        const std::size_t b = cell.find_first_not_of(" \r"), e = cell.find_last_not_of(" \r");
        out.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
        if (at == std::string::npos)
            return out;
        from = at + 1;
    }
}

std::string xml_text(const std::string& text) {
    std::string o;
    o.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&':
                o += "&amp;";
                break;
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '"':
                o += "&quot;";
                break;
            case '\'':
                o += "&#39;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

std::string show(const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);  // valid UTF-8
    // The library escapes the control characters below 0x20 but writes DEL as it is.
    for (size_t at = s.find('\x7f'); at != std::string::npos; at = s.find('\x7f', at))
        s.replace(at, 1, "\\u007f");
    if (s.size() > 60) {
        // Cut before a whole character: never inside a multi-byte UTF-8 sequence
        // (a continuation byte is 10xxxxxx), so the message stays valid UTF-8.
        size_t n = 57;
        while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0u) == 0x80u)
            --n;
        s = s.substr(0, n) + "...";
    }
    return s;
}

namespace {
// The path of keys and indices to the value being parsed (for pointers), and
// the refusals made while parsing: a duplicate key, nesting too deep.
class KeyPath {
public:
    explicit KeyPath(int max_depth) : max_depth_(max_depth) {}
    bool event(json::parse_event_t ev, json& parsed) {
        switch (ev) {
            case json::parse_event_t::object_start:
            case json::parse_event_t::array_start:
                if (int(stack_.size()) >= max_depth_)
                    throw Stop{pointer(stack_.size()), "(nesting)",
                               "nested deeper than " + std::to_string(max_depth_) + " levels"};
                stack_.push_back(Level{ev == json::parse_event_t::object_start, {}, {}, 0});
                break;
            case json::parse_event_t::object_end:
            case json::parse_event_t::array_end:
                stack_.pop_back();
                value_done();
                break;
            case json::parse_event_t::key: {
                const std::string k = parsed.get<std::string>();
                Level& l = stack_.back();
                l.key = k;
                if (!l.keys.insert(k).second)
                    throw Stop{pointer(stack_.size()), show(json(k)), "duplicate key"};
                break;
            }
            case json::parse_event_t::value:
                value_done();
                break;
        }
        return true;
    }

private:
    struct Level {
        bool object;
        std::set<std::string> keys;
        std::string key;
        std::size_t index;
    };
    std::string pointer(std::size_t upto) const {
        std::string p;
        for (std::size_t d = 0; d < upto && d < stack_.size(); ++d) {
            const Level& l = stack_[d];
            p += "/" + (l.object ? escape_pointer(l.key) : std::to_string(l.index));
        }
        return p.empty() ? std::string("/") : p;
    }
    void value_done() {  // a value of the enclosing array ended
        if (!stack_.empty() && !stack_.back().object)
            ++stack_.back().index;
    }
    int max_depth_;
    std::vector<Level> stack_;
};
}  // namespace

json parse(const std::string& text, const std::string& source, const Limits& lim, const char* whole) {
    if (text.size() > lim.max_bytes)
        throw InputError(source, "/", whole, "larger than " + std::to_string(lim.max_bytes) + " bytes");
    KeyPath path(lim.max_depth);
    auto cb = [&](int /*depth*/, json::parse_event_t ev, json& parsed) -> bool { return path.event(ev, parsed); };
    try {
        return json::parse(text, cb);
    } catch (const Stop& s) {
        throw InputError(source, s.pointer, s.value, s.reason);
    } catch (const json::parse_error& e) {
        throw InputError(source, "/", whole, "not valid JSON: " + without_prefix(e.what()));
    } catch (const json::out_of_range& e) {
        throw InputError(source, "/", whole, "number out of range: " + without_prefix(e.what()));
    } catch (const json::exception& e) {
        throw InputError(source, "/", whole, "not valid JSON: " + without_prefix(e.what()));
    }
}

json parse_file(const std::string& path, const Limits& lim) {
    return parse(read_file(path, lim.max_bytes), path, lim, "(file)");
}

Obj::Obj(const std::string& file, const json& j, std::string ptr) : file_(file), j_(j), ptr_(std::move(ptr)) {
    if (!j_.is_object())
        fail_here(show(j_), "must be an object");
}

const json& Obj::get(const std::string& key) {
    if (!has(key))
        fail(key, "(absent)", "required key missing");
    used_.insert(key);
    return j_.at(key);
}

double Obj::number(const std::string& key) { return number_at(file_, at(key), get(key)); }

std::optional<double> Obj::opt_number(const std::string& key) {
    return has(key) ? std::optional<double>(number(key)) : std::nullopt;
}

int64_t Obj::integer(const std::string& key, int64_t lo, int64_t hi) {
    return integer_at(file_, at(key), get(key), lo, hi);
}

bool Obj::boolean(const std::string& key) {
    const json& v = get(key);
    if (!v.is_boolean())
        fail(key, show(v), "must be true or false");
    return v.get<bool>();
}

std::string Obj::string(const std::string& key) {
    std::string s = prose(key);
    if (!is_text(s))
        fail(key, show(j_.at(key)), "must be text without control characters (a name, a path or a choice)");
    return s;
}

std::string Obj::prose(const std::string& key) {
    const json& v = get(key);
    if (!v.is_string())
        fail(key, show(v), "must be a string");
    return v.get<std::string>();
}

std::string Obj::choice(const std::string& key, const std::vector<std::string>& options, const std::string& def) {
    if (!has(key))
        return def;
    const std::string s = string(key);
    if (std::find(options.begin(), options.end(), s) == options.end()) {
        std::string list;
        for (const auto& o : options)
            list += (list.empty() ? "" : ", ") + o;
        fail(key, show(json(s)), "must be one of " + list);
    }
    return s;
}

const json& Obj::array(const std::string& key) {
    const json& v = get(key);
    if (!v.is_array())
        fail(key, show(v), "must be an array");
    return v;
}

void Obj::finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
        if (!used_.count(it.key()))
            fail(it.key(), show(it.value()), "unknown key");
    }
}

void Obj::fail(const std::string& key, const std::string& value, const std::string& why) const {
    throw InputError(file_, at(key), value, why);
}

void Obj::fail_here(const std::string& value, const std::string& why) const {
    throw InputError(file_, ptr_, value, why);
}

int64_t integer_at(const std::string& file, const std::string& ptr, const json& v, int64_t lo, int64_t hi) {
    int64_t n = 0;
    if (v.is_number_integer()) {
        if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX))
            throw InputError(file, ptr, show(v),
                             "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        n = v.get<int64_t>();
    } else {
        throw InputError(file, ptr, show(v),
                         v.is_number() ? "must be an integer (no fraction or exponent)" : "must be an integer");
    }
    if (n < lo || n > hi)
        throw InputError(file, ptr, show(v),
                         "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return n;
}

double number_at(const std::string& file, const std::string& ptr, const json& v) {
    if (!v.is_number())
        throw InputError(file, ptr, show(v), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d))
        throw InputError(file, ptr, show(v), "must be finite");
    return d;
}

std::optional<double> decimal(const std::string& text) {
    const size_t n = text.size();
    size_t k = 0;
    auto digits = [&] {
        const size_t from = k;
        while (k < n && text[k] >= '0' && text[k] <= '9')
            ++k;
        return k - from;
    };
    if (k < n && (text[k] == '+' || text[k] == '-'))
        ++k;
    const size_t whole = digits();
    size_t frac = 0;
    if (k < n && text[k] == '.') {
        ++k;
        frac = digits();
    }
    if (whole == 0 && frac == 0)
        return std::nullopt;
    if (k < n && (text[k] == 'e' || text[k] == 'E')) {
        ++k;
        if (k < n && (text[k] == '+' || text[k] == '-'))
            ++k;
        if (digits() == 0)
            return std::nullopt;
    }
    if (k != n)
        return std::nullopt;
    // The grammar is checked; from_chars (no locale) converts, without the '+' it does not take.
    const char* first = text.data() + (text[0] == '+' ? 1 : 0);
    double v = 0;
    const std::from_chars_result r = std::from_chars(first, text.data() + n, v);
    if (r.ec != std::errc() || r.ptr != text.data() + n || !std::isfinite(v) || (v != 0 && !std::isnormal(v)))
        return std::nullopt;
    return v;
}

}  // namespace ssm::json
