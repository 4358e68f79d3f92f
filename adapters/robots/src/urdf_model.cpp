// Implements: REQ-ROB-007
// SPDX-License-Identifier: Apache-2.0
#include "ssm/robots/urdf_model.hpp"

#include <cmath>
#include <console_bridge/console.h>
#include <map>
#include <set>
#include <sstream>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>
#include <vector>

#include "ssm/json/strict.hpp"

namespace ssm::robots {
namespace {

constexpr std::size_t kMaxUrdfBytes = 16u << 20;

// liburdfdom reports through console_bridge; keep its first error for the
// refusal and print nothing.
struct Capture : console_bridge::OutputHandler {
    std::string first_error;
    void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty())
            first_error = text;
    }
};

std::string hex(char c) {
    static const char digits[] = "0123456789abcdef";
    const auto u = static_cast<unsigned char>(c);
    return {digits[u >> 4], digits[u & 15]};
}

std::string attr(const TiXmlElement* e, const char* name) {
    const char* v = e->Attribute(name);
    return v ? std::string(v) : std::string();
}

// Whitespace-separated finite numbers, all of them; `n` of them.
bool numbers(const std::string& text, std::size_t n, std::vector<double>& out) {
    std::istringstream in(text);
    std::string tok;
    out.clear();
    while (in >> tok) {
        const std::optional<double> v = ssm::json::decimal(tok);  // REQ-INP-005
        if (!v)
            return false;
        out.push_back(*v);
    }
    return out.size() == n;
}

// The offset of the first byte that is not part of well-formed UTF-8 (a NUL
// byte included), or npos. TinyXML 2.6.2 steps over a multi-byte sequence by
// its lead byte's length without looking for the end of the text, so a lead
// byte near the end made it read past the buffer (found by fuzz_urdf).
std::size_t bad_utf8(const std::string& text) {
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t len = ssm::json::utf8_length(text, i);
        if (len == 0 || text[i] == 0)
            return i;
        i += len;
    }
    return std::string::npos;
}

struct Checker {
    std::string path;
    [[noreturn]] void fail(const std::string& what) const { throw UrdfError(path + ": " + what); }

    // A size attribute: `n` positive finite numbers.
    void positive(const TiXmlElement* g, const char* name, std::size_t n, const std::string& where) const {
        const char* v = g->Attribute(name);
        if (!v)
            fail(where + ": <" + std::string(g->Value()) + "> without '" + name + "'");
        std::vector<double> x;
        if (!numbers(v, n, x))
            fail(where + ": <" + std::string(g->Value()) + "> " + name + " '" + v + "' is not " + std::to_string(n) +
                 " finite number" + (n > 1 ? "s" : ""));
        for (double d : x)
            if (!(d > 0))
                fail(where + ": <" + std::string(g->Value()) + "> " + name + " '" + v + "' must be positive");
    }

    void collision(const TiXmlElement* c, const std::string& link, int k) const {
        const std::string where = "link '" + link + "': collision " + std::to_string(k + 1);
        const TiXmlElement* geo = c->FirstChildElement("geometry");
        if (!geo)
            fail(where + ": no <geometry>");
        if (geo->NextSiblingElement("geometry"))
            fail(where + ": more than one <geometry>");
        const TiXmlElement* g = geo->FirstChildElement();
        if (!g)
            fail(where + ": empty <geometry>");
        if (g->NextSiblingElement())
            fail(where + ": <geometry> with more than one shape");
        const std::string type = g->Value();
        if (type == "sphere")
            positive(g, "radius", 1, where);
        else if (type == "box")
            positive(g, "size", 3, where);
        else if (type == "cylinder") {
            positive(g, "radius", 1, where);
            positive(g, "length", 1, where);
        } else if (type == "mesh") {
            if (attr(g, "filename").empty())
                fail(where + ": <mesh> without a filename");
            if (g->Attribute("scale"))
                positive(g, "scale", 3, where);
        } else
            fail(where + ": geometry <" + type + "> is not a URDF shape (sphere, box, cylinder, mesh)");
    }

    // Per link, the number of <collision> elements; every link named once.
    std::map<std::string, int> links(const TiXmlElement* robot) const {
        std::map<std::string, int> collisions;
        for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
            const std::string name = attr(l, "name");
            if (name.empty())
                fail("a <link> without a name");
            if (collisions.count(name))
                fail("link '" + name + "' declared twice");
            int k = 0;
            for (const TiXmlElement* c = l->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision"))
                collision(c, name, k++);
            collisions[name] = k;
        }
        return collisions;
    }

    struct Tree {
        std::map<std::string, std::string> parent_of, joint_of;  // child link -> parent link, joint
        std::set<std::string> joints;
        std::vector<std::pair<std::string, std::string>> mimics;  // joint, master
    };

    // Every joint named once, between two declared links, each link with one parent.
    Tree joints(const TiXmlElement* robot, const std::map<std::string, int>& collisions) const {
        Tree t;
        for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
            const std::string name = attr(j, "name");
            if (name.empty())
                fail("a <joint> without a name");
            if (!t.joints.insert(name).second)
                fail("joint '" + name + "' declared twice");
            const TiXmlElement* p = j->FirstChildElement("parent");
            const TiXmlElement* c = j->FirstChildElement("child");
            if (!p || !c || attr(p, "link").empty() || attr(c, "link").empty())
                fail("joint '" + name + "': needs <parent link=...> and <child link=...>");
            const std::string parent = attr(p, "link"), child = attr(c, "link");
            for (const std::string& l : {parent, child})
                if (!collisions.count(l))
                    fail("joint '" + name + "': link '" + l + "' is not declared");
            if (parent == child)
                fail("joint '" + name + "': link '" + child + "' is its own parent");
            if (t.parent_of.count(child))
                fail("link '" + child + "' has two parents: joint '" + t.joint_of[child] + "' (from '" +
                     t.parent_of[child] + "') and joint '" + name + "' (from '" + parent + "')");
            t.parent_of[child] = parent;
            t.joint_of[child] = name;
            if (const TiXmlElement* m = j->FirstChildElement("mimic"))
                t.mimics.emplace_back(name, attr(m, "joint"));
        }
        return t;
    }

    // Each mimic names another joint that exists; no cycle of joints.
    void mimics_and_cycles(const Tree& t) const {
        for (const auto& [joint, master] : t.mimics) {
            if (master.empty())
                fail("joint '" + joint + "': <mimic> without a joint");
            if (master == joint)
                fail("joint '" + joint + "': mimics itself");
            if (!t.joints.count(master))
                fail("joint '" + joint + "': mimics joint '" + master + "', which does not exist");
        }
        // With one parent per link, a cycle is a walk upwards that never ends.
        for (const auto& start : t.parent_of) {
            std::string l = start.first;
            for (std::size_t steps = 0; t.parent_of.count(l); ++steps) {
                if (steps > t.parent_of.size())
                    fail("the joints form a cycle through link '" + start.first + "'");
                l = t.parent_of.at(l);
            }
        }
    }

    // No element name, attribute name or attribute value holds a control
    // character, a character reference such as &#10; included: names and
    // values are quoted in messages, one line each (spec/inputs.md rule 7),
    // and an XML parser that normalises attribute values (a tab or line break
    // to a space) would read another name.
    void text_attributes(const TiXmlElement* root) const {
        const auto control = [](const std::string& s) {  // the first control character, or 0
            for (const char ch : s)
                if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F)
                    return ch;
            return '\0';
        };
        std::vector<const TiXmlElement*> todo{root};  // no recursion: a deep file cannot exhaust the stack
        while (!todo.empty()) {
            const TiXmlElement* e = todo.back();
            todo.pop_back();
            const std::string element = e->ValueStr(), shown = ssm::json::show_text(element);
            if (const char ch = control(element))
                fail("element <" + shown + ">: a control character (0x" + hex(ch) + ") in an element name");
            for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
                const std::string name = a->Name(), v = a->ValueStr();
                if (const char ch = control(name))
                    fail("<" + shown + "> attribute '" + ssm::json::show_text(name) + "': a control character (0x" +
                         hex(ch) + ") in an attribute name");
                if (const char ch = control(v))
                    fail("<" + shown + "> " + name + " '" + ssm::json::show_text(v) + "': a control character (0x" +
                         hex(ch) + ") in an attribute value");
            }
            for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
                todo.push_back(c);
        }
    }

    // Returns, per link, the number of <collision> elements in the XML.
    std::map<std::string, int> check(const std::string& text) const {
        TiXmlDocument doc;
        doc.Parse(text.c_str());
        if (doc.Error())
            fail("not XML: line " + std::to_string(doc.ErrorRow()) + ": " + doc.ErrorDesc());
        const TiXmlElement* robot = doc.RootElement();
        if (!robot || std::string(robot->Value()) != "robot")
            fail("the root element is not <robot>");
        if (robot->NextSiblingElement())
            fail("more than one top-level element (a URDF has one <robot>)");
        text_attributes(robot);
        std::map<std::string, int> collisions = links(robot);
        mimics_and_cycles(joints(robot, collisions));
        return collisions;
    }
};

}  // namespace

// spec/urdf.md
urdf::ModelInterfaceSharedPtr load_urdf(const std::string& path) {
    std::string text;
    try {
        text = json::read_file(path, kMaxUrdfBytes);
    } catch (const json::InputError& e) {
        throw UrdfError(path + ": " + e.reason());  // a URDF is XML: no JSON pointer
    }
    const Checker chk{path};
    if (const std::size_t at = bad_utf8(text); at != std::string::npos)
        chk.fail("not UTF-8 text: byte " + std::to_string(at) + " (0x" + hex(text[at]) + ") " +
                 (text[at] == 0 ? "is a NUL" : "does not start a well-formed UTF-8 sequence"));
    const std::map<std::string, int> collisions = chk.check(text);
    Capture cap;
    console_bridge::useOutputHandler(&cap);
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
    console_bridge::restorePreviousOutputHandler();
    if (!model)
        chk.fail("not a valid URDF (liburdfdom: " +
                 (cap.first_error.empty() ? std::string("no reason given") : cap.first_error) + ")");
    std::vector<urdf::LinkSharedPtr> links;
    model->getLinks(links);
    if (links.size() != collisions.size())
        chk.fail("liburdfdom read " + std::to_string(links.size()) + " of the " + std::to_string(collisions.size()) +
                 " links");
    for (const auto& l : links) {
        const auto it = collisions.find(l->name);
        const int have = int(l->collision_array.size());
        if (it == collisions.end())
            chk.fail("liburdfdom invented link '" + l->name + "'");
        if (have != it->second)
            chk.fail("link '" + l->name + "': liburdfdom kept " + std::to_string(have) + " of its " +
                     std::to_string(it->second) + " <collision> elements (" +
                     (cap.first_error.empty() ? std::string("no reason given") : cap.first_error) + ")");
    }
    return model;
}

}  // namespace ssm::robots
