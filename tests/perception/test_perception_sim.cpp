// Moving-obstacle acceptance (issue 13) through the closed-loop harness on cim_lab, with the
// simulator's noise on (range noise, dropouts, wheel slip and scale errors): the tracker fed with
// the 6 m local window built from both lidars, ground truth from the World's obstacles.
// - Accuracy: a 0.5 m box at 0.3, 0.5 and 1.0 m/s, across the corridor and along it, the robot
//   standing or driving at 0.5 m/s: RMS velocity and position errors after 1 s of tracking.
// - False "moving" tracks: corridor_static driven end to end at 0.5 m/s, turns in place at 1 rad/s.
// - Identities: two people passing each other, 10 seeds.
// AMR_WRITE_DOC_IMAGES=1 writes docs/img/perception_tracks.png; AMR_PERCEPTION_TRACE=<case>
// (e.g. acrosss1.000000, alongd0.500000, people3, static) prints a case's frames (static: the
// ids flagged moving); AMR_PERCEPTION_DUMP=<dir> writes the picture of each frame with a moving
// track; AMR_PERCEPTION_WHEEL_ODOM=1 feeds the raw wheel odometry to tf instead of the odometry
// fusion (wheels + IMU gyro) that the real graph runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "amr/geometry/angles.hpp"
#include "perception_harness.hpp"

namespace {

using amr::geometry::Pose2;
using amr::geometry::Twist2;
using amr::harness::Harness;
using amr::harness::HarnessConfig;
using amr::perception_test::addPerceptionStages;
using amr::perception_test::Frame;
using amr::perception_test::trackerParams;
using amr::perception_test::writeScenario;

constexpr double kPi = 3.14159265358979323846;

HarnessConfig config(const std::filesystem::path& scenario, std::uint64_t seed) {
  HarnessConfig c;
  c.scenario_file = scenario;
  c.seed = seed;
  c.world.camera.enabled = false;  // the tracker uses the lidars; cameras cost time only
  // odom -> base_footprint comes from the odometry fusion (wheels + IMU gyro), as in the real
  // graph (amr_odom_fusion), not from the wheel odometry alone.
  c.wheel_odom_tf = amr::perception_test::wheelOdomRequested();
  // Debugging (docs/perception.md, Moving obstacles): the wheel odometry's errors, to tell the
  // tracker's failures from the odometry's.
  if (const char* e = std::getenv("AMR_PERCEPTION_ODOM_SLIP"); e != nullptr)
    c.world.odometry.slip_noise_std_fraction = std::atof(e);
  if (const char* e = std::getenv("AMR_PERCEPTION_ODOM_SCALE_ERROR"); e != nullptr)
    c.world.odometry.wheel_scale_error_std_fraction = std::atof(e);
  return c;
}

// World-frame velocity command -> body command, holding yaw 0 and the lateral position y_ref.
Twist2 hold(const Pose2& p, double vx_w, double y_ref) {
  const double vy_w = std::clamp(1.5 * (y_ref - p.y), -0.3, 0.3);
  const double wz = std::clamp(2.0 * amr::geometry::angleDifference(0.0, p.yaw), -0.8, 0.8);
  const double c = std::cos(p.yaw);
  const double s = std::sin(p.yaw);
  return {c * vx_w + s * vy_w, -s * vx_w + c * vy_w, wz};
}

struct CaseResult {
  std::size_t eval_frames = 0;      // frames that count and had a track 1 s into tracking
  std::size_t eligible_frames = 0;  // frames that count
  double rms_velocity = 0.0;
  double rms_position = 0.0;
  double max_position = 0.0;
  double first_confirmed_s = -1.0;
};

// A leg is a span of constant true velocity of the box. A frame of a leg counts when the box is
// in the window (2.7 m of the robot on each axis), wholly between the corridor's walls (in a
// door a jamb hides part of it; box_half_y_m: its half extent across), its velocity has been
// constant for 1 s, and 1 s has passed since a confirmed track first lay within 0.5 m of the box in
// this leg (or before it, if that track lasted into the leg). Of those frames, the nearest
// confirmed track within 0.5 m that is itself at least 1 s past its confirmation is scored; a frame
// without one is counted as not tracked (a track lost and found again starts its 1 s anew).
CaseResult evaluate(const std::vector<Frame>& frames, double box_half_y_m) {
  CaseResult r;
  double sv = 0.0;
  double sp = 0.0;
  std::int64_t leg_start = frames.empty() ? 0 : frames.front().t_ns;
  std::int64_t leg_tracked = -1;  // first confirmed track near the box in this leg
  Eigen::Vector2d last_v(1e9, 1e9);
  std::map<std::uint64_t, std::int64_t> confirmed_at;
  for (const Frame& f : frames) {
    for (const auto& t : f.tracks)
      confirmed_at.emplace(t.id, f.t_ns);
    const auto& b = f.truth.front();
    if ((b.velocity_mps - last_v).norm() > 0.05) {
      leg_start = f.t_ns;
      leg_tracked = -1;
    }
    last_v = b.velocity_mps;
    const Eigen::Vector2d rel = b.position_m - f.odom.translation();
    const bool in_window = std::abs(rel.x()) <= 2.7 && std::abs(rel.y()) <= 2.7;
    // The whole box between the corridor's walls (y -1 .. 1): in a door it is partly hidden.
    const bool in_corridor = std::abs(b.map_position_m.y()) + box_half_y_m <= 1.0;
    const amr::perception::Track* best = nullptr;
    for (const auto& t : f.tracks)
      if ((t.position_m - b.position_m).norm() < 0.5 &&
          (best == nullptr ||
           (t.position_m - b.position_m).norm() < (best->position_m - b.position_m).norm()))
        best = &t;
    if (best != nullptr) {
      if (r.first_confirmed_s < 0.0) r.first_confirmed_s = 1e-9 * static_cast<double>(f.t_ns);
      if (leg_tracked < 0) leg_tracked = std::min(f.t_ns, confirmed_at[best->id]);
    }
    const auto s = [](std::int64_t ns) { return 1e-9 * static_cast<double>(ns); };
    if (!in_window || !in_corridor || s(f.t_ns - leg_start) < 1.0 || leg_tracked < 0 ||
        s(f.t_ns - leg_tracked) < 1.0)
      continue;
    ++r.eligible_frames;
    if (best == nullptr || s(f.t_ns - confirmed_at[best->id]) < 1.0) continue;
    ++r.eval_frames;
    sv += (best->velocity_mps - b.velocity_mps).squaredNorm();
    const double ep = (best->position_m - b.position_m).norm();
    sp += ep * ep;
    r.max_position = std::max(r.max_position, ep);
  }
  if (r.eval_frames > 0) {
    r.rms_velocity = std::sqrt(sv / static_cast<double>(r.eval_frames));
    r.rms_position = std::sqrt(sp / static_cast<double>(r.eval_frames));
  }
  return r;
}

void trace(const std::vector<Frame>& frames) {
  for (const auto& f : frames) {
    std::printf("t %.2f robot %.2f %.2f %.3f truth %.2f %.2f v %.2f %.2f |", 1e-9 * f.t_ns,
                f.odom.x, f.odom.y, f.odom.yaw, f.truth[0].position_m.x(),
                f.truth[0].position_m.y(), f.truth[0].velocity_mps.x(),
                f.truth[0].velocity_mps.y());
    for (const auto& t : f.tracks)
      std::printf(" #%llu%s %.2f %.2f v %.2f %.2f", static_cast<unsigned long long>(t.id),
                  t.moving ? "m" : "", t.position_m.x(), t.position_m.y(), t.velocity_mps.x(),
                  t.velocity_mps.y());
    std::printf("\n    all:");
    for (const auto& t : f.all_tracks)
      std::printf(" #%llu%s h%d m%d %.2f %.2f", static_cast<unsigned long long>(t.id),
                  t.confirmed ? "c" : "", t.hits, t.misses, t.position_m.x(), t.position_m.y());
    std::printf("\n    det:");
    for (const auto& d : f.detections)
      std::printf(" %.2f %.2f r %.2f", d.position_m.x(), d.position_m.y(), d.radius_m);
    std::printf("\n");
  }
}

bool traceRequested(const std::string& what) {
  const char* env = std::getenv("AMR_PERCEPTION_TRACE");
  return env != nullptr && what == env;
}

struct AccuracyCase {
  std::string motion;  // across / along
  double speed_mps;
  bool driving;
};

// Across: the 2 m corridor alone gives a 1.0 m/s box 1.5 s in view, too short for 1 s of
// tracking after confirmation. So the box walks one straight line from the S1 workshop through its
// 1.5 m door (x 3 .. 4.5), across the corridor and through N1's door (x 4.5 .. 5.5) into N1:
// (3.45, -2.6) -> (5.35, 2.4), 21 degrees off the corridor's normal, 5.35 m, seen from the
// corridor over about 3 m of it. The robot stands at (6.2, 0), or drives to and fro between x 6.0
// and 7.0 at 0.5 m/s. Along: the box comes along the corridor's north half towards the robot (on
// the south half) and passes it; the robot stands at x 4 or drives east from x 2 at 0.5 m/s.
// Prints the table of docs/perception.md (Moving obstacles, Figures).
TEST(PerceptionSim, AccuracyOfABoxAcrossAndAlongTheCorridor) {
  std::printf(
      "moving box 0.5 x 0.5 m, local window 6 m, lidars merged; errors 1 s after a track's "
      "confirmation (and 1 s after the box's last change of velocity)\n"
      "  %-7s %-5s %-9s %7s %9s %11s %9s %9s\n",
      "motion", "m/s", "robot", "frames", "tracked", "confirm s", "RMS v", "RMS pos");
  const std::vector<AccuracyCase> cases = {
      {"across", 0.3, false}, {"across", 0.5, false}, {"across", 1.0, false}, {"along", 0.3, false},
      {"along", 0.5, false},  {"along", 1.0, false},  {"across", 0.3, true},  {"across", 0.5, true},
      {"across", 1.0, true},  {"along", 0.3, true},   {"along", 0.5, true},   {"along", 1.0, true},
  };
  const auto wall0 = std::chrono::steady_clock::now();
  for (const auto& k : cases) {
    const bool across = k.motion == "across";
    char body[1024];
    const double start_x = across ? (k.driving ? 6.0 : 6.2) : (k.driving ? 2.0 : 4.0);
    const double start_y = across ? 0.0 : -0.5;
    double duration = 7.0;
    if (across) {
      const Eigen::Vector2d a(3.45, -2.6);
      const Eigen::Vector2d b(5.35, 2.4);
      duration = (b - a).norm() / k.speed_mps;  // one pass, to the far end
      std::snprintf(body, sizeof body,
                    "seed: 5\nstart: {x: %.2f, y: %.2f, yaw: 0.0}\nobstacles:\n  - name: box\n"
                    "    shape: {type: box, size_x_m: 0.5, size_y_m: 0.5, height_m: 0.5}\n"
                    "    pose: {x: %.2f, y: %.2f}\n    motion:\n      type: waypoints\n"
                    "      waypoints: [[%.2f, %.2f], [%.2f, %.2f]]\n"
                    "      ping_pong: true\n      speed_mps: %.2f\n",
                    start_x, start_y, a.x(), a.y(), a.x(), a.y(), b.x(), b.y(), k.speed_mps);
    } else {
      const double bx = k.driving ? 5.5 : 6.8;
      std::snprintf(body, sizeof body,
                    "seed: 5\nstart: {x: %.2f, y: %.2f, yaw: 0.0}\nobstacles:\n  - name: box\n"
                    "    shape: {type: box, size_x_m: 0.5, size_y_m: 0.5, height_m: 0.5}\n"
                    "    pose: {x: %.2f, y: 0.5}\n    motion:\n      type: constant_velocity\n"
                    "      velocity_mps: [%.2f, 0.0]\n",
                    start_x, start_y, bx, -k.speed_mps);
    }
    Harness h(config(writeScenario("box_" + k.motion, body), 5));
    auto stage = addPerceptionStages(h, trackerParams());
    if (k.driving) {
      auto dir = std::make_shared<double>(1.0);
      h.setCommandSource([dir, across, start_y](double, const Harness& hh) {
        const Pose2 p = hh.world().truth().pose;
        if (across) {
          if (p.x > 7.0) *dir = -1.0;
          if (p.x < 6.0) *dir = 1.0;
        }
        return hold(p, 0.5 * *dir, start_y);
      });
    }
    const bool snapshot = !across && k.driving && k.speed_mps == 1.0;
    h.runFor(snapshot ? 1.6 : duration);
    if (snapshot) {
      stage->take_snapshot = true;
      h.runFor(duration - 1.6);
    }
    // The box's half extent across the corridor: 21 degrees of yaw across, none along.
    const double half_y = across ? 0.25 * (std::cos(0.364) + std::sin(0.364)) : 0.25;
    const CaseResult r = evaluate(stage->frames, half_y);
    if (traceRequested(k.motion + (k.driving ? "d" : "s") + std::to_string(k.speed_mps)))
      trace(stage->frames);
    std::printf(
        "  %-7s %-5.1f %-9s %7zu %8.0f%% %11.2f %7.3f %9.3f (max %.3f)\n", k.motion.c_str(),
        k.speed_mps, k.driving ? "0.5 m/s" : "standing", r.eval_frames,
        100.0 * static_cast<double>(r.eval_frames) / std::max<double>(1.0, r.eligible_frames),
        r.first_confirmed_s, r.rms_velocity, r.rms_position, r.max_position);
    const std::string what =
        k.motion + " " + std::to_string(k.speed_mps) + (k.driving ? " driving" : " standing");
    EXPECT_EQ(h.metrics()["collisions"], 0.0) << what;
    EXPECT_GE(r.eval_frames, 8U) << what;
    EXPECT_GE(static_cast<double>(r.eval_frames), 0.9 * static_cast<double>(r.eligible_frames))
        << what;
    EXPECT_LE(r.rms_velocity, 0.10) << what;
    EXPECT_LE(r.rms_position, 0.10) << what;
    if (snapshot && amr::perception_test::writeDocImages() && !stage->snapshot_foreground.empty()) {
      const std::string path = std::string(AMR_SOURCE_DIR) + "/docs/img/perception_tracks.png";
      amr::perception_test::writeDocImage(stage->snapshot_costmap, stage->snapshot_foreground,
                                          stage->frames[stage->snapshot_frame], path);
      std::printf("  wrote %s\n", path.c_str());
    }
  }
  std::printf("  wall time %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
}

// corridor_static driven end to end (x 1 -> 27) at 0.5 m/s, weaving past its four static
// obstacles, with a full turn in place at 1 rad/s at x 4, 12.5, 18 and 24. Every track flagged
// "moving" is false (nothing moves); counted once per id.
// The robot first stands 2 s, as at start-up, so the odometry fusion learns the gyro's bias.
// With the fused odometry none is flagged; with the raw wheel odometry
// (AMR_PERCEPTION_WHEEL_ODOM=1) 8 are (docs/perception.md, Moving obstacles).
// AMR_PERCEPTION_TRACE=static lists them and the odometry's drift (along / across the heading).
TEST(PerceptionSim, StaticObstaclesAndWallsGiveAtMostOneMovingTrackPerMinute) {
  constexpr double kStartStillS = 2.0;
  Harness h(
      config(std::filesystem::path(AMR_SOURCE_DIR) / "config/scenarios/corridor_static.yaml", 1));
  auto stage = addPerceptionStages(h, trackerParams());
  struct Drive {
    std::size_t next_turn = 0;
    bool turning = false;
    double turned_rad = 0.0;
    double last_yaw = 0.0;
    bool done = false;
  };
  auto d = std::make_shared<Drive>();
  const std::vector<double> turns = {4.0, 12.5, 18.0, 24.0};
  h.setCommandSource([d, turns](double t_s, const Harness& hh) {
    // The robot stands while the graph starts: the odometry fusion learns the gyro's bias.
    if (t_s < kStartStillS) return Twist2{};
    const Pose2 p = hh.world().truth().pose;
    if (d->turning) {
      d->turned_rad += std::abs(amr::geometry::angleDifference(p.yaw, d->last_yaw));
      d->last_yaw = p.yaw;
      if (d->turned_rad < 2.0 * kPi - 0.05) return Twist2{0.0, 0.0, 1.0};
      d->turning = false;
    }
    if (d->next_turn < turns.size() && p.x >= turns[d->next_turn]) {
      ++d->next_turn;
      d->turning = true;
      d->turned_rad = 0.0;
      d->last_yaw = p.yaw;
      return Twist2{0.0, 0.0, 1.0};
    }
    if (p.x >= 27.0) {
      d->done = true;
      return Twist2{0.0, 0.0, 0.0};
    }
    // The free side of each obstacle: box_a (6, 0.45), cylinder (10, -0.45), box_b (15, 0.4),
    // sphere (20, -0.5).
    const double y_ref = p.x < 7.2 ? -0.45 : p.x < 11.0 ? 0.45 : p.x < 16.0 ? -0.5 : 0.45;
    return hold(p, 0.5, y_ref);
  });
  double driven_s = 0.0;
  h.runFor(kStartStillS);
  while (!d->done && h.timeS() < 110.0) {
    h.runFor(0.1);
    if (!d->done) driven_s += 0.1;
  }
  std::set<std::uint64_t> moving;
  std::set<std::uint64_t> confirmed;
  for (const Frame& f : stage->frames)
    for (const auto& t : f.tracks) {
      confirmed.insert(t.id);
      if (t.moving) moving.insert(t.id);
    }
  if (traceRequested("static")) {
    // Per id flagged moving: where and when it was born and first flagged, how far it travelled,
    // the nearest scenario obstacle, and whether the robot was turning.
    struct Life {
      const Frame* born = nullptr;
      const Frame* flagged = nullptr;
      Eigen::Vector2d p0, p1, pf;
      double vmax = 0.0;
      int frames = 0;
    };
    std::map<std::uint64_t, Life> lives;
    for (const Frame& f : stage->frames)
      for (const auto& t : f.tracks) {
        Life& l = lives[t.id];
        if (l.born == nullptr) {
          l.born = &f;
          l.p0 = t.position_m;
        }
        if (t.moving && l.flagged == nullptr) {
          l.flagged = &f;
          l.pf = t.position_m;
        }
        l.p1 = t.position_m;
        l.vmax = std::max(l.vmax, t.velocity_mps.norm());
        ++l.frames;
      }
    // How fast a static point 1.5 m beside the robot moves in odom (the odometry's error).
    for (std::size_t i = 7; i < stage->frames.size(); i += 7) {
      const Frame& a = stage->frames[i - 7];
      const Frame& b = stage->frames[i];
      const Pose2 pa = a.odom * a.true_pose.inverse();  // odom_from_map
      const Pose2 pb = b.odom * b.true_pose.inverse();
      const Pose2 q = a.true_pose * Pose2{0.0, 1.5, 0.0};
      const Eigen::Vector2d dq = (pb * q).translation() - (pa * q).translation();
      const double dts = 1e-9 * static_cast<double>(b.t_ns - a.t_ns);
      const double ca = std::cos(b.odom.yaw);
      const double sa = std::sin(b.odom.yaw);
      std::printf(
          "  drift t %.1f wz %.2f: %.3f m/s (along %.3f, across %.3f); yaw error %.3f rad\n",
          1e-9 * b.t_ns, b.true_twist.wz, dq.norm() / dts, (ca * dq.x() + sa * dq.y()) / dts,
          (-sa * dq.x() + ca * dq.y()) / dts, amr::geometry::angleDifference(pb.yaw, 0.0));
    }
    for (const auto& [id, l] : lives) {
      if (l.flagged == nullptr) continue;
      double near = 1e9;
      for (const auto& o : l.flagged->truth)
        near = std::min(near, (o.position_m - l.pf).norm());
      const Eigen::Vector2d rel = l.pf - l.flagged->odom.translation();
      std::printf(
          "  #%llu born %.2f flagged %.2f at %.2f %.2f (rel %.2f %.2f) robot wz %.2f vx %.2f "
          "| net %.2f vmax %.2f frames %d nearest obstacle %.2f\n",
          static_cast<unsigned long long>(id), 1e-9 * l.born->t_ns, 1e-9 * l.flagged->t_ns,
          l.pf.x(), l.pf.y(), rel.x(), rel.y(), l.flagged->true_twist.wz, l.flagged->true_twist.vx,
          (l.p1 - l.p0).norm(), l.vmax, l.frames, near);
    }
  }
  const double minutes = driven_s / 60.0;
  std::printf(
      "corridor_static driven x 1 -> %.1f at 0.5 m/s with 4 full turns at 1 rad/s: %.2f min of "
      "driving, %zu confirmed tracks, %zu flagged moving (%.2f per minute), %zu frames\n",
      h.world().truth().pose.x, minutes, confirmed.size(), moving.size(),
      static_cast<double>(moving.size()) / minutes, stage->frames.size());
  EXPECT_TRUE(d->done) << "x " << h.world().truth().pose.x;
  EXPECT_EQ(h.metrics()["collisions"], 0.0);
  EXPECT_EQ(d->next_turn, 4U);
  EXPECT_LE(static_cast<double>(moving.size()), minutes);
}

// Two people (cylinders r 0.25 m) walk at 0.8 m/s on crossing diagonals in the N1 lab in front
// of the standing robot, B 0.85 s after A, so they come within ~0.6 m of each other. Around the
// span where they are closer than 1 m: the confirmed track nearest each person (within 0.4 m)
// just before it and just after it must be the same, and the two different.
TEST(PerceptionSim, TwoPeopleCrossingKeepTheirTracks) {
  const char* body =
      "start: {x: 2.3, y: 2.6, yaw: 0.0}\nobstacles:\n"
      "  - name: a\n    shape: {type: cylinder, radius_m: 0.25, height_m: 1.7}\n"
      "    pose: {x: 3.2, y: 1.6}\n    motion: {type: waypoints, waypoints: [[3.2, 1.6], "
      "[5.2, 3.8]], speed_mps: 0.8, ping_pong: true}\n"
      "  - name: b\n    shape: {type: cylinder, radius_m: 0.25, height_m: 1.7}\n"
      "    pose: {x: 3.2, y: 3.8}\n    motion: {type: waypoints, waypoints: [[3.2, 3.8], "
      "[5.2, 1.6]], speed_mps: 0.8, ping_pong: true, start_time_s: 0.85}\n";
  const auto scenario = writeScenario("two_people", std::string("seed: 1\n") + body);
  int kept = 0;
  std::string detail;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Harness h(config(scenario, seed));
    auto stage = addPerceptionStages(h, trackerParams());
    h.runFor(4.6);  // to the far ends
    std::vector<std::size_t> close;
    for (std::size_t i = 0; i < stage->frames.size(); ++i) {
      const auto& tr = stage->frames[i].truth;
      if ((tr[0].position_m - tr[1].position_m).norm() < 1.0) close.push_back(i);
    }
    const auto nearest = [&](std::size_t i, int who) -> std::uint64_t {
      const Frame& f = stage->frames[i];
      const amr::perception::Track* best = nullptr;
      for (const auto& t : f.tracks) {
        const double e = (t.position_m - f.truth[who].position_m).norm();
        if (e < 0.4 && (best == nullptr || e < (best->position_m - f.truth[who].position_m).norm()))
          best = &t;
      }
      return best == nullptr ? 0 : best->id;
    };
    bool ok = !close.empty() && close.front() > 0 && close.back() + 1 < stage->frames.size();
    std::uint64_t a0 = 0, b0 = 0, a1 = 0, b1 = 0;
    if (ok) {
      a0 = nearest(close.front() - 1, 0);
      b0 = nearest(close.front() - 1, 1);
      a1 = nearest(close.back() + 1, 0);
      b1 = nearest(close.back() + 1, 1);
      ok = a0 != 0 && b0 != 0 && a0 != b0 && a0 == a1 && b0 == b1;
    }
    kept += ok ? 1 : 0;
    char line[160];
    std::snprintf(line, sizeof line, "  seed %2llu: a #%llu -> #%llu, b #%llu -> #%llu %s\n",
                  static_cast<unsigned long long>(seed), static_cast<unsigned long long>(a0),
                  static_cast<unsigned long long>(a1), static_cast<unsigned long long>(b0),
                  static_cast<unsigned long long>(b1), ok ? "kept" : "LOST");
    detail += line;
    if (traceRequested("people" + std::to_string(seed))) trace(stage->frames);
  }
  std::printf(
      "two people crossing (0.8 m/s, ~0.6 m apart at the closest): both keep their tracks "
      "in %d of 10 seeded runs\n%s",
      kept, detail.c_str());
  EXPECT_GE(kept, 8);
}

}  // namespace
