// Implements: REQ-SIM-003, REQ-SIM-004, REQ-SIM-005, REQ-PER-013, REQ-SIM-011
// SPDX-License-Identifier: Apache-2.0
#include "ssm/pipeline/replay.hpp"

#include <sstream>

#include "ssm/json/strict.hpp"
#include "ssm/output/atomic.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <opencv2/imgproc.hpp>

#include "ssm/pipeline/errors.hpp"
#include "ssm/pipeline/frames.hpp"
#include "ssm/pipeline/ground_truth.hpp"
#include "ssm/pipeline/plot.hpp"
#include "ssm/perception/png.hpp"
#include "ssm/perception/tracking.hpp"
#include "ssm/robots/joint_log.hpp"
#include "ssm/robots/robots.hpp"
#include "ssm/robots/sim_nao.hpp"

namespace ssm::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

json frame_json(double t, const std::vector<std::string>& names, const std::vector<perception::Person3D>& persons,
                const std::vector<std::string>* joint_names, const std::vector<double>* q, double joints_t,
                const std::vector<uint32_t>* ids) {
    json frame = {{"t", t}, {"persons", json::array()}};
    for (size_t n = 0; n < persons.size(); ++n) {
        const auto& p = persons[n];
        json kp = json::object();
        for (size_t i = 0; i < p.kp.size() && i < names.size(); ++i)
            if (p.kp[i].present && !names[i].empty())
                kp[names[i]] = {p.kp[i].p.x(), p.kp[i].p.y(), p.kp[i].p.z(), p.kp[i].confidence};
        json person = {{"keypoints", kp}};
        if (ids && n < ids->size() && (*ids)[n] != 0u)
            person["id"] = (*ids)[n];
        frame["persons"].push_back(person);
    }
    if (joint_names && q) {
        json jv = json::object();
        for (size_t n = 0; n < joint_names->size() && n < q->size(); ++n)
            jv[(*joint_names)[n]] = (*q)[n];
        frame["robot"] = {{"t", joints_t}, {"joints", jv}};
    }
    return frame;
}

namespace {
// A simulated session's ground truth: one JSON line per frame.
std::vector<sim::Truth> read_ground_truth(const std::string& path, size_t frames) {
    std::vector<sim::Truth> truth;
    std::istringstream g(ssm::json::read_file(path, std::size_t(1) << 30));
    std::string line;
    size_t n = 0;
    while (std::getline(g, line)) {
        ++n;
        const std::string where = path + ":" + std::to_string(n);
        try {
            truth.push_back(sim::truth_from_json(ssm::json::parse(line, where)));
        } catch (const ssm::json::InputError&) {
            throw;
        } catch (const std::exception& e) {
            throw std::runtime_error(where + ": " + e.what());
        }
    }
    if (truth.size() != frames)
        throw std::runtime_error(path + ": " + std::to_string(truth.size()) + " lines for " + std::to_string(frames) +
                                 " frames");
    return truth;
}

// The script's name from simulation.json, read strictly.
std::string simulation_script(const std::string& dir) {
    const std::string spath = (fs::path(dir) / "simulation.json").string();
    const json sj = ssm::json::parse_file(spath);
    ssm::json::Obj so(spath, sj, "");
    (void)so.string("generator");
    const std::string script = so.string("script");
    if (so.has("description"))
        (void)so.prose("description");
    if (!so.get("seed").is_number_integer())
        so.fail("seed", ssm::json::show(sj["seed"]), "must be an integer");
    (void)so.number("fps");
    (void)so.integer("width", 1, 100000);
    (void)so.integer("height", 1, 100000);
    (void)so.string_or("camera", "d435");          // REQ-SIM-009, written only when not the default
    (void)so.boolean_or("robot_rendered", false);  // REQ-SIM-010 (sessions written before it have no robot)
    if (so.has("noise")) {
        ssm::json::Obj no = so.object("noise");
        for (const char* k :
             {"pixel_sigma", "dropout", "conf_min", "conf_max", "occluded_conf", "depth_sigma_at_1m", "depth_holes"})
            (void)no.number(k);
        no.finish();
    }
    if (so.has("errors")) {  // REQ-SIM-008, written only when a model is on
        ssm::json::Obj eo = so.object("errors");
        for (const char* k : {"swap", "ghost", "jitter_px", "jitter_s", "edge", "dark_holes"})
            (void)eo.number(k);
        (void)eo.integer("shadow_px", 0, 20);
        (void)eo.boolean("visibility_at_reported");
        (void)eo.number_or("robot_person", 0.0);  // written only when on
        eo.finish();
    }
    (void)so.string_or("robot", "");  // REQ-SIM-011, written only when not the Nao left arm
    so.finish();
    return script;
}
const char* const kLoggedPose = "the session's joint log (the robot in the picture)";

// The log's last sample at or before t; none before the first.
std::optional<size_t> log_sample(const robots::JointLog& log, double t) {
    size_t n = 0;
    while (n < log.t.size() && log.t[n] <= t + 1e-9)
        ++n;
    return n == 0 ? std::nullopt : std::optional<size_t>(n - 1);
}

// The values of joints `names` in sample n (the Nao arm's by default).
// Throws RequestError for a log without one of them.
std::vector<double> arm_joints(const robots::JointLog& log, size_t n, const std::string& file,
                               const std::vector<std::string>& names = robots::SimulatedArm::joint_names()) {
    std::vector<double> q;
    for (const std::string& jn : names) {
        const auto it = std::find(log.joints.begin(), log.joints.end(), jn);
        if (it == log.joints.end())
            throw RequestError(file + ": no column for joint " + jn);
        q.push_back(log.q[n][size_t(it - log.joints.begin())]);
    }
    return q;
}

// The values of joints `names` of the sample at or before t; empty before the first.
std::vector<double> logged_arm_joints(const robots::JointLog& log, double t, const std::string& file,
                                      const std::vector<std::string>& names = robots::SimulatedArm::joint_names()) {
    const std::optional<size_t> n = log_sample(log, t);
    return n ? arm_joints(log, *n, file, names) : std::vector<double>{};
}

// A robot's capsules at joint values q (its motion's joint order).
}  // namespace

std::vector<perception::RobotCapsule> robot_capsules(const sim::SimRobot& robot, const std::vector<double>& q) {
    std::vector<perception::RobotCapsule> out;
    for (const sim::Part& part : robot.body(q).parts)
        out.push_back({part.c.a, part.c.b, part.c.r});
    return out;
}

std::vector<perception::RobotCapsule> nao_arm_mask(const robots::JointLog& log, double t, const std::string& file) {
    const std::vector<double> q = logged_arm_joints(log, t, file);
    return q.empty() ? std::vector<perception::RobotCapsule>{} : robot_capsules(*sim::nao_robot(), q);
}

std::shared_ptr<const sim::SimRobot> cell_robot(const config::CellConfig& cc) {
    if (cc.urdf) {
        try {
            return sim::urdf_robot(cc.urdf_path, cc.urdf->base_link, cc.urdf->specs, robots::SimNaoParams{}.period_s);
        } catch (const std::exception& e) {
            throw RequestError(cc.file + ": /robot/urdf: " + e.what());
        }
    }
    if (cc.chain && cc.chain_name == "nao_left_arm")
        return sim::nao_robot();
    throw RequestError(cc.file +
                       ": the simulator and the replay drive a robot from joint values: the configuration needs "
                       "robot.chain nao_left_arm or robot.urdf");
}

ReplaySource session_source(const std::string& dir) {
    ReplaySource src;
    src.session = perception::load_session(dir);
    src.frames = src.session.frames.size();
    if (!src.session.joints.empty())
        src.joints = robots::read_joint_log(src.session.joints);
    // Simulated sessions carry their ground truth (one JSON line per frame).
    std::vector<sim::Truth> truth;
    if (!src.session.ground_truth.empty()) {
        truth = read_ground_truth(src.session.ground_truth, src.frames);
        // The script, for the ground truth between frames.
        const std::string script = simulation_script(dir);
        try {
            src.script = sim::builtin_script(script);
        } catch (const std::exception&) {
            src.script.reset();  // an unknown script: checked at frame times only (reported, never PASS)
        }
    }
    for (const auto& f : src.session.frames)
        src.times.push_back(f.t);
    src.pictured = src.joints ? kLoggedPose : "none: the session has no joint log";
    const perception::Session s = src.session;
    src.frame = [s, truth](size_t k, ReplayFrameIn& f) {
        const perception::SessionFrame& sf = s.frames.at(k);
        f.t = sf.t;
        f.pictured_q.clear();  // the replay poses it from the log with its robot's joints
        f.keypoints = perception::read_openpose(sf.keypoints, s.model);
        f.depth = perception::load_depth_png(sf.depth);
        f.color_path = sf.color;
        f.color.release();
        f.truth.reset();
        if (!truth.empty())
            f.truth = truth[k];
    };
    return src;
}

ReplaySource simulated_source(const sim::Script& script, const sim::SimParams& p, bool robot_as_recorded) {
    ReplaySource src;
    const sim::Camera cam = sim::camera_for(p);
    src.session.model = perception::PoseModel::Coco18;
    src.session.intrinsics = cam.in;
    src.session.lift.max_depth_m = std::min(src.session.lift.max_depth_m, cam.max_range_m);  // as write_session
    src.session.calibration = cam.pose;
    src.frames = sim::frame_count(script, p);
    for (size_t k = 0; k < src.frames; ++k)
        src.times.push_back(double(k) / p.fps);
    src.script = script;
    auto buf = std::make_shared<sim::SimFrame>();  // reused: no fresh image per frame
    // The robot in the picture (REQ-SIM-010): the closed-loop robot at this frame, or the recording's.
    const auto recorded = std::make_shared<const std::vector<std::vector<double>>>(
        robot_as_recorded ? sim::open_loop_joints(script, p) : std::vector<std::vector<double>>{});
    src.pictured = !p.render_robot     ? "none: the robot is not rendered"
                   : robot_as_recorded ? kLoggedPose
                                       : "the simulated robot's (closed loop; the robot in the picture)";
    src.robot = p.robot ? p.robot : sim::nao_robot();
    src.frame = [script, p, cam, buf, recorded](size_t k, ReplayFrameIn& f) {
        const std::vector<double>& q = recorded->empty() ? f.robot_q : recorded->at(k);
        sim::render_frame_into(script, p, cam, k, *buf, q.empty() ? nullptr : &q);
        f.pictured_q = p.render_robot ? q : std::vector<double>{};
        f.t = buf->t;
        f.keypoints = buf->keypoints;
        f.depth.width = buf->depth.width;
        f.depth.height = buf->depth.height;
        f.depth.raw.swap(buf->depth.raw);  // ping-pong between two buffers
        f.color = buf->color;
        f.color_path.clear();
        f.truth = buf->truth;
    };
    return src;
}

namespace {
std::vector<double> chain_q(const config::CellConfig& cc, const std::vector<std::string>& names,
                            const std::vector<double>& q) {
    if (cc.urdf) {  // its mimic joints follow their masters
        std::map<std::string, double> named;
        for (size_t n = 0; n < names.size() && n < q.size(); ++n)
            named[names[n]] = q[n];
        return cc.urdf->joint_values(named);
    }
    std::vector<double> out;
    for (const std::string& n : cc.joint_names) {
        const auto it = std::find(names.begin(), names.end(), n);
        out.push_back(it == names.end() ? 0.0 : q[size_t(it - names.begin())]);
    }
    return out;
}
json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
}  // namespace

namespace {
json keypoint_counts(const perception::LiftCounts& c) {
    using perception::Missing;
    return {{"lifted", c[Missing::none]},
            {"not_detected", c[Missing::not_detected]},
            {"outside_image", c[Missing::outside_image]},
            {"no_depth", c[Missing::no_depth]},
            {"not_deprojected", c[Missing::not_deprojected]},
            {"skeleton_dropped", c[Missing::skeleton]},
            {"on_robot", c[Missing::on_robot]}};
}
// One replay: the step loop (perception -> kernel -> simulated robot), then the
// summary and the ground truth. Adapter code.
class Replayer {
public:
    Replayer(const ReplaySource& src, const config::CellConfig& cc, const ReplayOptions& o)
        : src_(src),
          cc_(cc),
          o_(o),
          robot_(cell_robot(cc)),
          arm_(robot_->motion.joints),
          body_names_(robot_->keypoints),
          inputs_(cc.urdf ? cc.urdf->input_joints : cc.joint_names),
          names_(perception::pose_model_names(src.session.model)),
          kernel_names_(monitored(names_, cc.human)),
          min_conf_(cc.kernel->min_confidence),
          nao_(robots::SimNaoParams{}, robot_->motion) {}

    ReplayResult run() {
        check_request();
        start_kernel();
        if (cc_.kernel->reach_speed_m_s > 0.0) {  // REQ-PER-011: the tracker's gap is the bound's
            perception::TrackerParams tp;
            tp.speed_m_s = cc_.kernel->reach_speed_m_s;
            tp.max_gap_s = cc_.kernel->reach_gap_s;
            tracker_.emplace(tp);
        }
        thresholds();
        between_checked_ = o_.closed_loop && src_.script.has_value();
        for (size_t k = 0; k < src_.frames; ++k) {
            step(k);
            if (o_.progress)
                o_.progress(k + 1, src_.frames);
        }
        summarize();
        res_.robot = robot_;
        return std::move(res_);
    }

private:
    void check_request() {
        for (const std::string& n : inputs_) {  // the frames name the cell's input joints
            const auto it = std::find(arm_.begin(), arm_.end(), n);
            if (it == arm_.end())
                throw RequestError(cc_.file + ": joint '" + n + "' is not a joint of the simulated " + robot_->name);
            input_slot_.push_back(size_t(it - arm_.begin()));
        }
        if (src_.robot && src_.robot->motion.joints != arm_)
            throw RequestError(cc_.file + ": the cell's robot (" + robot_->name + ", joint " + arm_.front() +
                               ", ...) is not the one the simulated source renders (" + src_.robot->name + ")");
        if (!o_.closed_loop && !src_.joints)
            throw RequestError("the session has no joint log: replay it in closed loop");
        // Implements: REQ-PER-012 (a cell on a subset of the session's keypoints replays by name)
        for (const std::string& n : cc_.human)
            if (std::find(names_.begin(), names_.end(), n) == names_.end())
                throw RequestError(cc_.file + ": /human/keypoints: '" + n +
                                   "' is not a keypoint of the session's pose model " +
                                   perception::pose_model_name(src_.session.model));
    }

    // The cell's input joint values from the robot's (motion order).
    std::vector<double> cell_inputs(const std::vector<double>& q) const {
        std::vector<double> out;
        for (size_t s : input_slot_)
            out.push_back(s < q.size() ? q[s] : 0.0);
        return out;
    }

    // The session's keypoint names, "" for those the cell does not monitor: the
    // skeleton check uses every keypoint, the kernel gets the cell's (REQ-PER-012).
    static std::vector<std::string> monitored(const std::vector<std::string>& names,
                                              const std::vector<std::string>& cell) {
        std::vector<std::string> out;
        for (const std::string& n : names)
            out.push_back(std::find(cell.begin(), cell.end(), n) != cell.end() ? n : std::string());
        return out;
    }

    void start_kernel() {
        ssm_config_error e;
        ssm_config_error_init(&e);
        if (ssm_monitor_init(mon_.get(), cc_.kernel.get(), &e) != SSM_OK)
            throw std::runtime_error("kernel refused a validated configuration");
        if (ssm_monitor_set_chain(mon_.get(), cc_.chain.get(), &e) != SSM_OK)
            throw std::runtime_error("kernel refused the chain");
    }

    // The pair's plot must be writable as one file of the output folder, and not
    // the plot of an earlier pair (REQ-SIM-004): refused before the first frame.
    static void check_plot_name(const std::string& h, const std::string& r,
                                std::map<std::string, std::string>& plot_of) {
        const std::string name = plot_file_name(h, r), pair = h + ":" + r;
        if (name.find('/') != std::string::npos)
            throw RequestError("--pair " + pair + ": its plot's file name '" + name +
                               "' cannot hold '/'; choose other --pairs");
        if (name.size() > 255)
            throw RequestError("--pair " + pair + ": its plot's file name is " + std::to_string(name.size()) +
                               " bytes, longer than a file name can be (255); choose other --pairs");
        const auto [it, fresh] = plot_of.emplace(name, pair);
        if (!fresh)
            throw RequestError("--pairs: " + it->second + " and " + pair + " would both be plotted into '" + name +
                               "'");
    }

    // The thresholds of the requested pairs, and S_g in the bodies' keypoint
    // order (COCO-18 human; the robot body's, for the Nao arm end_effector,
    // wrist, elbow) when the cell monitors all of them.
    void thresholds() {
        const size_t nh = cc_.human.size(), nr = cc_.robot.size();
        std::vector<double> sg(nh * nr), sd(nh * nr), sdr(nh * nr);
        ssm_config_error e;
        ssm_config_error_init(&e);
        if (ssm_separation_matrices(cc_.kernel.get(), sg.data(), sd.data(), sdr.data(), sg.size(), &e) != SSM_OK)
            throw std::runtime_error("kernel refused the matrices");
        res_.s_g_min = *std::min_element(sg.begin(), sg.end());
        std::map<std::string, std::string> plot_of;  // file name -> the pair plotted into it
        for (const auto& [h, r] : o_.pairs) {
            const int hi = cc_.human_index(h), ri = cc_.robot_index(r);
            if (hi < 0)
                throw RequestError("--pair " + h + ":" + r + ": '" + h + "' is not a human keypoint of " + cc_.file);
            if (ri < 0)
                throw RequestError("--pair " + h + ":" + r + ": '" + r + "' is not a robot keypoint of " + cc_.file);
            check_plot_name(h, r, plot_of);
            pidx_.push_back({hi, ri});
            res_.s_g.push_back(sg[size_t(hi) * nr + size_t(ri)]);
            res_.s_d.push_back(sd[size_t(hi) * nr + size_t(ri)]);
            res_.s_d_red.push_back(sdr[size_t(hi) * nr + size_t(ri)]);
        }
        PairThresholds t;
        bool ok = true;
        for (const std::string& hn : sim::coco18_names()) {
            const int hi = cc_.human_index(hn);
            ok = ok && hi >= 0;
            std::vector<double> row;
            for (const std::string& rn : body_names_) {
                const int ri = cc_.robot_index(rn);
                ok = ok && ri >= 0;
                row.push_back(ok ? sg[size_t(hi) * nr + size_t(ri)] : 0.0);
                t.max_s_g = std::max(t.max_s_g, row.back());
            }
            t.s_g.push_back(row);
        }
        if (ok) {
            pair_sg_ = t;
            full_speed_sg_ = full_speed_thresholds(t);
        }
        if (ok && cc_.kernel->speed_policy == SSM_SPEED_ISO15066)
            level_thresholds(t);
    }

    // Under the iso15066 speed policy the robot may move closer than S_g at a
    // lower speed: the truth while moving at speed fraction f is checked
    // against S_g with S_p of the lowest level at or above f (REQ-KER-071).
    void level_thresholds(const PairThresholds& t) {
        const ssm_config& k = *cc_.kernel;
        for (uint32_t l = 0; l < k.n_speed_levels; ++l) {
            PairThresholds at = t;
            at.max_s_g = 0.0;
            for (auto& row : at.s_g)
                for (double& v : row) {
                    v += k.speed_s_p_m[l] - k.s_p_m;
                    at.max_s_g = std::max(at.max_s_g, v);
                }
            level_sg_.push_back(at);
        }
    }
    // What a pair's true distance must clear for full speed to be warranted: S_g with
    // S_p_red (paper policy: below S_d_red the kernel slows), or with the top level's S_p
    // (iso15066 policy).
    PairThresholds full_speed_thresholds(PairThresholds t) const {
        const ssm_config& k = *cc_.kernel;
        const double add = k.speed_policy == SSM_SPEED_ISO15066 ? k.speed_s_p_m[k.n_speed_levels - 1] - k.s_p_m
                                                                : k.s_p_red_m - k.s_p_m;
        t.max_s_g = 0.0;
        for (auto& row : t.s_g)
            for (double& v : row) {
                v += add;
                t.max_s_g = std::max(t.max_s_g, v);
            }
        return t;
    }

    const PairThresholds& sg_at(double rate) const {
        if (level_sg_.empty())
            return *pair_sg_;
        const double top = double(level_sg_.size() - 1);
        const double l = std::min(top, std::ceil(rate * top - 1e-9));
        return level_sg_[size_t(std::max(0.0, l))];
    }

    // One frame: joints, lifting, the kernel step, the robot, and what is measured.
    void step(size_t k) {
        in_.robot_q = o_.closed_loop ? nao_.sense(src_.times.at(k)) : std::vector<double>{};
        src_.frame(k, in_);
        ReplayRecord rec;
        rec.t = in_.t;
        const std::optional<double> joints_t = joints(rec);
        const std::vector<perception::RobotCapsule> robot = pictured_robot();
        const auto persons = perception::lift_frame(src_.session, in_.keypoints, in_.depth, &skeleton_, in_.t,
                                                    robot.empty() ? nullptr : &robot);
        counts_.add(persons);
        // Person ids only for a cell with the reachability bound (REQ-KER-072):
        // other cells' frames stay as they were.
        std::vector<uint32_t> ids;
        if (tracker_)
            ids = tracker_->assign(in_.t, persons);
        const std::vector<double> qin = cell_inputs(rec.joints);
        const std::string line = frame_json(in_.t, kernel_names_, persons, joints_t ? &inputs_ : nullptr,
                                            joints_t ? &qin : nullptr, joints_t.value_or(0), tracker_ ? &ids : nullptr)
                                     .dump();
        const LineResult lr = step_line(*mon_, cc_, line, scratch_, last_now_);
        rec.decision = lr.decision;
        rec.problem = lr.problem;
        rec.cause = cause(lr.decision, persons);
        if (o_.closed_loop) {
            nao_.command(in_.t, o_.test_force_normal ? 1.0 : lr.decision.speed_fraction);
            rec.moving = nao_.rate() > 1e-12;
        } else if (!res_.records.empty()) {
            rec.moving = rec.joints != res_.records.back().joints;
        }
        pair_distances(rec, persons, joints_t.has_value());
        if (in_.truth && joints_t) {
            truth(k, rec, persons);
        } else {
            lift_errors_.push_back({});
        }
        rec.keypoints = in_.keypoints;
        res_.decision_lines.push_back(decision_line(lr.decision, cc_, lr.t, lr.problem, long(k)));
        res_.records.push_back(std::move(rec));
    }

    // The robot mask's geometry (REQ-PER-013): the robot's capsules at the
    // joint values of the robot in the picture (a recorded session's: its
    // joint log's sample at or before the frame); none when they are not
    // known or the mask is off.
    std::vector<perception::RobotCapsule> pictured_robot() {
        if (!src_.robot && src_.joints)
            in_.pictured_q = logged_arm_joints(*src_.joints, in_.t, src_.session.joints, arm_);
        std::vector<perception::RobotCapsule> out;
        if (!o_.robot_mask || in_.pictured_q.empty())
            return out;
        ++masked_frames_;
        return robot_capsules(*robot_, in_.pictured_q);
    }

    // The joint values of this frame: the simulated robot's (closed loop) or the
    // log's sample at or before it (open loop); their time, if any.
    std::optional<double> joints(ReplayRecord& rec) {
        if (o_.closed_loop) {
            rec.joints = in_.robot_q;  // sensed at the frame time before the frame was made (step)
            return in_.t;
        }
        const robots::JointLog& log = *src_.joints;
        const std::optional<size_t> n = log_sample(log, in_.t);
        if (!n)
            return std::nullopt;
        rec.joints = arm_joints(log, *n, src_.session.joints, arm_);
        return log.t[*n];
    }

    bool counts_as_present(const perception::Person3D& p, size_t i) const {
        return p.kp[i].present && p.kp[i].confidence >= min_conf_;
    }

    // Why the robot is not at full speed (the summary reports first times per cause).
    std::string cause(const ssm_decision& d, const std::vector<perception::Person3D>& persons) const {
        if (d.mode == SSM_MODE_NORMAL)
            return "";
        if (d.faults != 0)
            return "fault";
        if (d.flags & SSM_FLAG_MISSING_UNBOUNDED)
            return "unbounded_person";
        if (d.has_pair && d.pair.person < persons.size()) {
            const auto it = std::find(names_.begin(), names_.end(), cc_.human.at(d.pair.human));
            // A missing keypoint: the reachability bound's when the deciding
            // pair's distance is that bound's, else the skeleton's (REQ-KER-072).
            if (it != names_.end() && !counts_as_present(persons[d.pair.person], size_t(it - names_.begin())))
                return (d.flags & SSM_FLAG_PAIR_REACH) ? "reach_missing" : "bounded_missing";
        }
        return "measured";
    }

    // Pair distances from the perceived keypoints and the arm's keypoints.
    void pair_distances(ReplayRecord& rec, const std::vector<perception::Person3D>& persons, bool have_joints) const {
        std::vector<Eigen::Vector3d> rk;
        if (have_joints)
            rk = robots::forward_eigen(*cc_.chain, chain_q(cc_, arm_, rec.joints));
        for (const auto& [hi, ri] : pidx_) {
            std::optional<double> best;
            const auto it = std::find(names_.begin(), names_.end(), cc_.human[size_t(hi)]);
            if (it != names_.end() && !rk.empty()) {
                const size_t i = size_t(it - names_.begin());
                for (const auto& p : persons)
                    if (counts_as_present(p, i)) {
                        const double d = (p.kp[i].p - rk[size_t(ri)]).norm();
                        best = best ? std::min(*best, d) : d;
                    }
            }
            rec.pair_distance.push_back(best);
        }
    }

    // Ground truth of a simulated frame: body distance, lift errors per
    // keypoint, the per-pair truth while the arm moves, and between frames.
    void truth(size_t k, ReplayRecord& rec, const std::vector<perception::Person3D>& persons) {
        const sim::Body robot = robot_->body(rec.joints);
        rec.truth_distance = sim::body_distance(in_.truth->human, robot);
        LiftErrors le;
        if (!persons.empty() && persons[0].kp.size() == in_.truth->human.keypoints.size()) {
            double worst = 0;
            bool any = false;
            for (size_t i = 0; i < persons[0].kp.size(); ++i) {
                if (!counts_as_present(persons[0], i))
                    continue;
                const double err = (persons[0].kp[i].p - in_.truth->human.keypoints[i]).norm();
                worst = std::max(worst, err);
                any = true;
                le.all.push_back({int(i), err});
                if (err > kPerceptionToleranceM)
                    le.over.push_back({int(i), err});
            }
            if (any)
                rec.lift_error = worst;
        }
        lift_errors_.push_back(le);
        if (!pair_sg_)
            return;
        TruthSample ts;
        ts.t = in_.t;
        ts.moving = rec.moving;
        ts.frame = k;
        if (ts.moving)
            ts.truth = instant_truth(in_.truth->human, robot, sg_at(nao_.rate()));  // only moving instants are checked
        ts.body_distance = *rec.truth_distance;
        truth_samples_.push_back(ts);
        availability(rec, robot, ts);
        if (between_checked_ && k + 1 < src_.frames)
            truth_between(k);
    }

    // Implements: REQ-SIM-007
    // Spurious: not at full speed though every pair cleared its full-speed threshold by
    // more than the tolerance (the conservative assignment makes this an undercount).
    // Missed: at full speed while moving and some pair below its S_g.
    void availability(ReplayRecord& rec, const sim::Body& robot, const TruthSample& ts) const {
        if (rec.decision.mode != SSM_MODE_NORMAL)
            rec.spurious = instant_truth(in_.truth->human, robot, *full_speed_sg_).margin > kPerceptionToleranceM;
        else if (ts.moving)
            rec.missed = ts.truth.margin < 0.0;
    }

    // Between this frame and the next: the script's person and a copy of the
    // simulated robot under the commands given so far, at 4x the frame rate.
    void truth_between(size_t k) {
        robots::SimulatedArm ahead = nao_;
        const double dt = src_.times[k + 1] - in_.t;
        for (int m = 1; m < 4; ++m) {
            TruthSample b;
            b.t = in_.t + dt * m / 4.0;
            b.at_frame = false;
            b.frame = k;
            const sim::Body rb = robot_->body(ahead.sense(b.t));
            b.moving = ahead.rate() > 1e-12;
            const sim::Body hb =
                sim::human_body(src_.script->dims, sim::pose_at(*src_.script, b.t), src_.script->floor_z);
            if (b.moving)
                b.truth = instant_truth(hb, rb, sg_at(ahead.rate()));
            b.body_distance = sim::body_distance(hb, rb);
            truth_samples_.push_back(b);
        }
    }

    // The summary: time per mode, first times, transitions, faults, the worst
    // margin, first times per cause, keypoint counts and the ground truth.
    void summarize() {
        const auto& R = res_.records;
        std::map<std::string, double> in_mode = {{"NORMAL", 0}, {"REDUCED", 0}, {"STOP", 0}};
        std::optional<double> first_reduced, first_stop, resumed;
        json transitions = json::array(), faults = json::object();
        size_t problems = 0;
        size_t worst = 0;
        const double dt_last = R.size() > 1 ? R[R.size() - 1].t - R[R.size() - 2].t : 0;
        for (size_t k = 0; k < R.size(); ++k) {
            const ssm_decision& d = R[k].decision;
            const double dt = k + 1 < R.size() ? R[k + 1].t - R[k].t : dt_last;
            in_mode[ssm_mode_name(d.mode)] += dt;
            if (d.mode == SSM_MODE_REDUCED && !first_reduced)
                first_reduced = R[k].t;
            if (d.mode == SSM_MODE_STOP && !first_stop)
                first_stop = R[k].t;
            if (d.mode == SSM_MODE_NORMAL && first_stop && !resumed)
                resumed = R[k].t;
            if (!R[k].problem.empty())
                ++problems;
            for (uint32_t b = 0; b < SSM_FAULT_COUNT; ++b)
                if (d.faults & (1u << b))
                    faults[ssm_fault_name(1u << b)] = faults.value(ssm_fault_name(1u << b), 0) + 1;
            if (d.has_pair && d.pair.robot != SSM_NO_INDEX &&
                (!R[worst].decision.has_pair || R[worst].decision.pair.robot == SSM_NO_INDEX ||
                 d.margin_m < R[worst].decision.margin_m))
                worst = k;
            if (k == 0 || d.mode != R[k - 1].decision.mode)
                transitions.push_back(transition(R[k], k));
        }
        json s = {
            {"frames", R.size()},
            {"duration_s", R.empty() ? 0.0 : R.back().t - R.front().t},
            {"config", cc_.file},
            {"config_hash", cc_.hash},
            {"robot", o_.closed_loop ? "simulated " + robot_->name + ", closed loop (adapters/robots SimulatedArm)"
                                     : "the session's joint log (" + robot_->name + ")"},
            {"time_in_mode_s", in_mode},
            {"first_reduced_t", opt(first_reduced)},
            {"first_stop_t", opt(first_stop)},
            {"resumed_t", opt(resumed)},
            {"by_cause", by_cause()},
            {"transitions", transitions},
            {"faults", faults},
            {"frames_with_problem", problems},
            {"keypoints", keypoint_counts(counts_)},
            {"robot_mask",
             {{"on", o_.robot_mask},
              {"margin_m", src_.session.lift.robot_margin_m},
              {"frames_masked", masked_frames_},
              {"pose", src_.pictured}}}};
        s["worst_margin"] = worst_margin(worst);
        ground_truth(s);
        if (full_speed_sg_)
            s["availability"] = availability_summary();
        res_.summary = s;
    }

    // Seconds of spurious slowdown per cause and of missed full speed (spec/simulation.md).
    json availability_summary() const {
        const auto& R = res_.records;
        const double dt_last = R.size() > 1 ? R[R.size() - 1].t - R[R.size() - 2].t : 0;
        json spurious = json::object();
        double slowed = 0, spurious_total = 0, missed = 0, normal_moving = 0;
        for (size_t k = 0; k < R.size(); ++k) {
            const double dt = k + 1 < R.size() ? R[k + 1].t - R[k].t : dt_last;
            if (R[k].spurious) {
                slowed += dt;
                if (*R[k].spurious) {
                    spurious[R[k].cause] = spurious.value(R[k].cause, 0.0) + dt;
                    spurious_total += dt;
                }
            }
            if (R[k].missed) {
                normal_moving += dt;
                missed += *R[k].missed ? dt : 0.0;
            }
        }
        return {{"claim",
                 "spurious: below full speed while every pair's true distance exceeded its full-speed threshold "
                 "(S_g with S_p_red, or with the top level's S_p) by more than the tolerance; missed: at full speed "
                 "while moving with some pair below its S_g"},
                {"tolerance_m", kPerceptionToleranceM},
                {"slowed_s", slowed},
                {"spurious_s", spurious_total},
                {"spurious_by_cause_s", spurious},
                {"full_speed_moving_s", normal_moving},
                {"missed_s", missed}};
    }

    json transition(const ReplayRecord& r, size_t k) const {
        const ssm_decision& d = r.decision;
        json tr = {{"t", r.t}, {"frame", k}, {"mode", ssm_mode_name(d.mode)}};
        if (d.has_pair) {
            tr["human"] = cc_.human.at(d.pair.human);
            tr["robot"] = d.pair.robot == SSM_NO_INDEX ? json(nullptr) : json(cc_.robot.at(d.pair.robot));
            if (d.pair.robot != SSM_NO_INDEX)
                tr["distance"] = d.distance_m, tr["threshold"] = d.threshold_m;
        }
        return tr;
    }

    json worst_margin(size_t worst) const {
        const auto& R = res_.records;
        if (R.empty() || !R[worst].decision.has_pair || R[worst].decision.pair.robot == SSM_NO_INDEX)
            return nullptr;
        const ssm_decision& d = R[worst].decision;
        return {{"margin", d.margin_m},
                {"t", R[worst].t},
                {"human", cc_.human.at(d.pair.human)},
                {"robot", cc_.robot.at(d.pair.robot)},
                {"distance", d.distance_m},
                {"threshold", d.threshold_m}};
    }

    // The same first times per cause, so that a one-frame dropout is not
    // reported as "the robot stopped" for a measured approach.
    json by_cause() const {
        const auto& R = res_.records;
        json out = json::object();
        std::vector<const char*> causes = {"measured", "bounded_missing", "unbounded_person", "fault"};
        if (cc_.kernel->reach_speed_m_s > 0.0)
            causes.insert(causes.begin() + 2, "reach_missing");  // REQ-KER-072
        for (const char* cause : causes) {
            std::optional<double> fr, fs, rs;
            for (size_t k = 0; k < R.size(); ++k) {
                const ssm_decision& d = R[k].decision;
                if (R[k].cause == cause && d.mode == SSM_MODE_REDUCED && !fr)
                    fr = R[k].t;
                if (R[k].cause == cause && d.mode == SSM_MODE_STOP && !fs)
                    fs = R[k].t;
                if (d.mode == SSM_MODE_NORMAL && fs && !rs)
                    rs = R[k].t;
            }
            size_t frames_stop = 0, frames_reduced = 0;
            for (const auto& r : R) {
                frames_stop += r.cause == cause && r.decision.mode == SSM_MODE_STOP;
                frames_reduced += r.cause == cause && r.decision.mode == SSM_MODE_REDUCED;
            }
            out[cause] = {{"first_reduced_t", opt(fr)},
                          {"first_stop_t", opt(fs)},
                          {"resumed_t", opt(rs)},
                          {"frames_stop", frames_stop},
                          {"frames_reduced", frames_reduced}};
        }
        return out;
    }

    // Ground truth (spec/simulation.md): per pair, while the arm moves.
    void ground_truth(json& s) const {
        bool have_truth = false;
        for (const auto& r : res_.records)
            have_truth = have_truth || r.truth_distance.has_value();
        if (have_truth && pair_sg_) {
            s["ground_truth"] = ground_truth_summary(truth_samples_, lift_errors_, sim::coco18_names(), body_names_,
                                                     kPerceptionToleranceM, between_checked_);
        } else if (have_truth) {
            s["ground_truth"] = {
                {"verdict",
                 "incomplete: the cell does not monitor every COCO-18 keypoint and every robot body keypoint"},
                {"pass", false}};
        }
    }

    const ReplaySource& src_;
    const config::CellConfig& cc_;
    const ReplayOptions& o_;
    const std::shared_ptr<const sim::SimRobot> robot_;  // the cell's (REQ-SIM-011)
    const std::vector<std::string>& arm_;               // its joints
    const std::vector<std::string>& body_names_;        // its body's keypoints (the ground truth's)
    const std::vector<std::string> inputs_;             // the joints the cell's frames name
    std::vector<size_t> input_slot_;                    // their places in arm_
    const std::vector<std::string>& names_;
    const std::vector<std::string> kernel_names_;
    const double min_conf_;
    std::unique_ptr<ssm_monitor> mon_ = std::make_unique<ssm_monitor>();
    ReplayResult res_;
    std::vector<std::pair<int, int>> pidx_;
    std::optional<PairThresholds> pair_sg_;
    std::optional<PairThresholds> full_speed_sg_;  // availability (spurious slowdowns)
    std::vector<PairThresholds> level_sg_;         // per speed level (iso15066 policy)
    bool between_checked_ = false;
    std::vector<TruthSample> truth_samples_;
    std::vector<LiftErrors> lift_errors_;
    robots::SimulatedArm nao_;  // the cell's robot closing the loop
    Frame scratch_;
    int64_t last_now_ = 0;
    ReplayFrameIn in_;
    perception::LiftCounts counts_;  // every missing keypoint counted by reason (REQ-PER-010)
    size_t masked_frames_ = 0;       // frames lifted with the robot mask (REQ-PER-013)
    // Tracks persons when the cell bounds missing keypoints by their reach.
    std::optional<perception::PersonTracker> tracker_;
    perception::SkeletonHistory skeleton_;  // the skeleton check's previous frame (REQ-PER-006)
};
}  // namespace

std::string plot_file_name(const std::string& human, const std::string& robot) {
    return "distance_" + human + "_" + robot + ".svg";
}

ReplayResult replay(const ReplaySource& src, const config::CellConfig& cc, const ReplayOptions& o) {
    return Replayer(src, cc, o).run();
}

namespace {

using ssm::output::write_in_dir;

cv::Mat overlay(const ReplaySource& src, const config::CellConfig& cc, const ReplayResult& r, size_t k) {
    ReplayFrameIn in;
    src.frame(k, in);
    cv::Mat img =
        in.color.empty() && !in.color_path.empty() ? perception::read_png_bgr(in.color_path) : in.color.clone();
    if (img.empty())
        return img;
    const ReplayRecord& rec = r.records[k];
    const double min_conf = cc.kernel->min_confidence;
    // The skeleton of the session's pose model (the body model's default limbs).
    const std::vector<perception::SkeletonLimb> limbs = perception::skeleton_limbs(src.session.model);
    for (const auto& p : in.keypoints.people) {
        for (const auto& l : limbs) {
            if (std::max(l.a, l.b) >= p.kp.size())
                continue;
            const auto &a = p.kp[l.a], &b = p.kp[l.b];
            if (a.present && b.present && a.confidence >= min_conf && b.confidence >= min_conf)
                cv::line(img, cv::Point2d(a.x, a.y), cv::Point2d(b.x, b.y), cv::Scalar(60, 220, 60), 2, cv::LINE_AA);
        }
        for (const auto& a : p.kp)
            if (a.present)
                cv::circle(img, cv::Point2d(a.x, a.y), 4,
                           a.confidence >= min_conf ? cv::Scalar(0, 255, 255) : cv::Scalar(128, 128, 128), -1,
                           cv::LINE_AA);
    }
    // The robot: the axes of its capsules and its keypoints, projected into the image.
    const sim::Body rb = r.robot->body(rec.joints);
    const auto pixel = [&src](const Eigen::Vector3d& w) {
        const Eigen::Vector3d pc = src.session.calibration.R.transpose() * (w - src.session.calibration.t);
        const auto q = perception::project(src.session.intrinsics, pc);
        return q ? std::optional<cv::Point2d>(cv::Point2d(q->x(), q->y())) : std::nullopt;
    };
    for (const sim::Part& part : rb.parts) {
        const auto a = pixel(part.c.a), b = pixel(part.c.b);
        if (a && b)
            cv::line(img, *a, *b, cv::Scalar(255, 80, 255), 3, cv::LINE_AA);
    }
    for (const Eigen::Vector3d& w : rb.keypoints)
        if (const auto q = pixel(w))
            cv::circle(img, *q, 5, cv::Scalar(255, 0, 255), -1, cv::LINE_AA);
    const ssm_decision& d = rec.decision;
    const cv::Scalar c = d.mode == SSM_MODE_STOP      ? cv::Scalar(40, 40, 230)
                         : d.mode == SSM_MODE_REDUCED ? cv::Scalar(0, 150, 255)
                                                      : cv::Scalar(60, 170, 60);
    cv::rectangle(img, cv::Rect(0, 0, img.cols, 34), c, -1);
    char text[200];
    if (d.has_pair && d.pair.robot != SSM_NO_INDEX)
        std::snprintf(text, sizeof text, "t=%.2fs %s  %s-%s d=%.2fm thr=%.2fm", rec.t, ssm_mode_name(d.mode),
                      cc.human.at(d.pair.human).c_str(), cc.robot.at(d.pair.robot).c_str(), d.distance_m,
                      d.threshold_m);
    else
        std::snprintf(text, sizeof text, "t=%.2fs %s", rec.t, ssm_mode_name(d.mode));
    cv::putText(img, text, cv::Point(8, 23), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    return img;
}
}  // namespace

namespace {

// Who decided a frame's mode, for the plot of pair (hi, ri): a fault, a
// missing keypoint, this pair or another (REQ-SIM-004).
int band_why(const ReplayRecord& rec, int hi, int ri) {
    if (rec.cause == "fault")
        return DistancePlot::kFault;
    if (rec.cause == "unbounded_person" || rec.cause == "bounded_missing" || rec.cause == "reach_missing")
        return DistancePlot::kMissing;
    const ssm_decision& d = rec.decision;
    const bool mine = d.has_pair && int(d.pair.human) == hi && int(d.pair.robot) == ri;
    return mine ? DistancePlot::kThisPair : DistancePlot::kOtherPair;
}

// The distance plot of every requested pair, written into tmp; their names, and HTML for them.
json write_distance_plots(const fs::path& tmp, const config::CellConfig& cc, const ReplayOptions& o,
                          const ReplayResult& r, std::string& html) {
    json plots = json::array();
    for (size_t i = 0; i < o.pairs.size(); ++i) {
        DistancePlot p;
        p.title = o.pairs[i].first + " - " + o.pairs[i].second + " (" + cc.name + ")";
        p.s_d = r.s_d[i];
        p.s_d_red = r.s_d_red[i];
        p.s_g = r.s_g_min;
        bool truth = false;
        std::vector<std::optional<double>> tv;
        const int hi = cc.human_index(o.pairs[i].first), ri = cc.robot_index(o.pairs[i].second);
        for (const auto& rec : r.records) {
            p.t.push_back(rec.t);
            p.distance.push_back(rec.pair_distance[i]);
            p.mode.push_back(int(rec.decision.mode));
            p.why.push_back(band_why(rec, hi, ri));
            tv.push_back(rec.truth_distance);
            truth = truth || rec.truth_distance.has_value();
        }
        if (truth)
            p.truth = tv;
        const std::string name = plot_file_name(o.pairs[i].first, o.pairs[i].second);
        write_in_dir(tmp / name, distance_svg(p));
        plots.push_back(name);
        using ssm::json::xml_text;  // names are text (REQ-INP-006), but may hold < & "
        html += "<h2>" + xml_text(o.pairs[i].first + " / " + o.pairs[i].second) + "</h2><img src=\"" + xml_text(name) +
                "\" alt=\"" + xml_text(name) + "\">\n";
    }
    return plots;
}

// The overlay's frame: the closest true approach, else the smallest margin (records not empty).
size_t overlay_frame(const ReplayResult& r) {
    size_t pick = 0;
    bool found = false;
    for (size_t k = 0; k < r.records.size(); ++k) {
        const auto& a = r.records[k];
        if (a.truth_distance) {
            if (!found || *a.truth_distance < *r.records[pick].truth_distance)
                pick = k, found = true;
        }
    }
    if (!found)
        for (size_t k = 0; k < r.records.size(); ++k)
            if (r.records[k].decision.margin_m < r.records[pick].decision.margin_m)
                pick = k;
    return pick;
}

}  // namespace

void write_replay(const std::string& dir, const ReplaySource& src, const config::CellConfig& cc, const ReplayOptions& o,
                  const ReplayResult& r) {
    // Never over the session it reads or the configuration (REQ-OUT-002).
    output::AtomicDir out(dir, o.force, {src.session.dir, cc.file});
    const fs::path tmp = out.tmp();
    std::string lines;
    for (const auto& l : r.decision_lines)
        lines += l + "\n";
    write_in_dir(tmp / "decisions.jsonl", lines);
    json summary = r.summary;
    std::string html =
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>ssm replay</title></head><body "
        "style=\"font-family:sans-serif\">\n<h1>ssm replay</h1>\n<p>configuration " +
        ssm::json::xml_text(cc.file) + " (sha256:" + cc.hash + ")</p>\n";
    summary["plots"] = write_distance_plots(tmp, cc, o, r, html);
    if (!r.records.empty()) {
        const size_t pick = overlay_frame(r);
        const cv::Mat img = overlay(src, cc, r, pick);
        if (!img.empty()) {
            if (!perception::write_png((tmp / "overlay.png").string(), img))
                throw std::runtime_error((tmp / "overlay.png").string() + ": cannot write");
            summary["overlay"] = {{"file", "overlay.png"}, {"frame", pick}, {"t", r.records[pick].t}};
            html += "<h2>Frame " + std::to_string(pick) +
                    " (closest approach)</h2><img src=\"overlay.png\" alt=\"overlay\">\n";
        }
    }
    html += "<h2>Summary</h2><pre>" + ssm::json::xml_text(summary.dump(1)) + "</pre>\n</body></html>\n";
    write_in_dir(tmp / "summary.json", summary.dump(1) + "\n");
    write_in_dir(tmp / "index.html", html);
    out.commit();
}

}  // namespace ssm::pipeline
