// The simulated graph as child processes, for the process tests that run the stack beside the
// simulator (costmaps, mapping, tracker, planner, controller, navigator), as
// config/launch/sim.yaml runs them: one place that knows each node's parameters file and the
// arguments a simulated run needs, and how the graph is stopped.
#pragma once

#include <signal.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "process.hpp"
#include "stop.hpp"

namespace amr::test {

struct SimGraphOptions {
  // The simulator's and robot_state_publisher's parameters. demo.yaml leaves odom ->
  // base_footprint to amr_odom_fusion (the simulator's publish_tf off); sim.yaml publishes it.
  std::string sim_params = "config/params/sim.yaml";
  std::string scenario_file;          // empty: the parameters file's
  std::vector<std::string> sim_args;  // more simulator arguments, e.g. {"--rate", "2"}
  bool odom_fusion = false;           // needs sim_params demo.yaml
  bool scan_fusion = true;            // lidars only (no depth images)
  bool mapping = true;
  bool localization = true;  // on cim_lab from (initial_x_m, 0, 0); false: SLAM
  double initial_x_m = 1.0;
  double initial_std_xy_m = 0.05;
  std::vector<std::string> mapping_args;  // more amr_mapping arguments
  bool global_costmap = false;
  bool local_costmap = false;     // config/params/local_costmap.yaml (odom, rolling window)
  bool obstacle_tracker = false;  // config/params/obstacle_tracker.yaml
  bool planner = false;
  bool controller = false;                   // config/params/controller.yaml
  std::vector<std::string> controller_args;  // more amr_controller arguments
  bool navigator = false;                    // config/params/navigator.yaml
  std::vector<std::string> navigator_args;   // more amr_navigator arguments
};

class SimGraph {
 public:
  explicit SimGraph(const SimGraphOptions& o) {
    const auto src = [](const std::string& rel) { return sourceDir() + "/" + rel; };
    std::vector<std::string> sim = {"--name",          "simulator", "--params-file",
                                    src(o.sim_params), "--param",   "camera.enabled:=false"};
    if (!o.scenario_file.empty()) {
      sim.push_back("--param");
      sim.push_back("scenario_file:=" + o.scenario_file);
    }
    sim.insert(sim.end(), o.sim_args.begin(), o.sim_args.end());
    start("simulator", "amr_simulator", sim);
    start("robot_state_publisher", "amr_robot_state_publisher",
          {"--name", "robot_state_publisher", "--params-file", src(o.sim_params)});
    const std::vector<std::string> sim_time = {"--param", "use_sim_time:=true"};
    if (o.odom_fusion)
      start("odom_fusion", "amr_odom_fusion",
            with({"--name", "odom_fusion", "--params-file", src("config/params/odom_fusion.yaml")},
                 sim_time));
    if (o.scan_fusion)
      start("scan_fusion", "amr_scan_fusion",
            with({"--name", "scan_fusion", "--params-file", src("config/params/scan_fusion.yaml"),
                  "--param", "depth_topics:=[]", "--param", "camera_info_topics:=[]", "--param",
                  "camera_frames:=[]"},
                 sim_time));
    if (o.mapping) {
      std::vector<std::string> mapping = {
          "--name",        "mapping",
          "--params-file", src("config/params/mapping.yaml"),
          "--param",       o.localization ? "mode:=localization" : "mode:=slam"};
      if (o.localization) {
        mapping = with(mapping, {"--param", "map_yaml:=config/maps/cim_lab.yaml", "--param",
                                 "initial_pose.mode:=pose", "--param",
                                 "initial_pose.x_m:=" + std::to_string(o.initial_x_m), "--param",
                                 "initial_pose.std_xy_m:=" + std::to_string(o.initial_std_xy_m)});
      }
      start("mapping", "amr_mapping", with(with(mapping, sim_time), o.mapping_args));
    }
    if (o.global_costmap)
      start("global_costmap", "amr_costmap",
            with({"--name", "global_costmap", "--params-file",
                  src("config/params/global_costmap.yaml")},
                 sim_time));
    if (o.local_costmap)
      start("local_costmap", "amr_costmap",
            with({"--name", "local_costmap", "--params-file",
                  src("config/params/local_costmap.yaml")},
                 sim_time));
    if (o.obstacle_tracker)
      start("obstacle_tracker", "amr_obstacle_tracker",
            with({"--name", "obstacle_tracker", "--params-file",
                  src("config/params/obstacle_tracker.yaml")},
                 sim_time));
    if (o.planner)
      start("planner", "amr_planner",
            with({"--name", "planner", "--params-file", src("config/params/planner.yaml")},
                 sim_time));
    if (o.controller)
      start(
          "controller", "amr_controller",
          with(with({"--name", "controller", "--params-file", src("config/params/controller.yaml")},
                    sim_time),
               o.controller_args));
    if (o.navigator)
      start("navigator", "amr_navigator",
            with(with({"--name", "navigator", "--params-file", src("config/params/navigator.yaml")},
                      sim_time),
                 o.navigator_args));
  }

  ChildProcess& simulator() { return *processes_.front().second; }
  // The process started as `name` (e.g. "controller"), or null.
  ChildProcess* process(const std::string& name) {
    for (auto& [n, p] : processes_)
      if (n == name) return p.get();
    return nullptr;
  }
  std::vector<NamedProcess> processes() {
    std::vector<NamedProcess> out;
    for (auto& [n, p] : processes_)
      out.push_back({n, p.get()});
    return out;
  }
  // Stops every node with `sig` at once (as `amr launch` does) and waits up to `timeout` for all
  // of them: how each ended (stop.hpp).
  std::vector<ExitReport> stop(int sig = SIGINT,
                               std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    return stopAll(processes(), sig, timeout);
  }
  // Every process's output, each under "--- <name>".
  std::string output() const {
    std::string out;
    for (const auto& [name, process] : processes_)
      out += "--- " + name + "\n" + process->output();
    return out;
  }

 private:
  static std::vector<std::string> with(std::vector<std::string> args,
                                       const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  void start(const std::string& name, const std::string& binary,
             const std::vector<std::string>& args) {
    processes_.emplace_back(name, std::make_unique<ChildProcess>(binDir() + "/" + binary, args));
  }

  std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> processes_;
};

}  // namespace amr::test
