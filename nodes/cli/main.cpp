// amr: the command-line tool. Subcommands: launch, topic (list|echo|hz|pub), node list, types,
// emulate (scout|rplidar), map save, plan, goal, cancel.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cli_commands.hpp"
#include "cli_validate.hpp"
#include "emulate.hpp"
#include "goal.hpp"
#include "map_save.hpp"
#include "plan.hpp"

namespace {

// CLI11 says only "A subcommand is required" for `amr frobnicate`: name the unknown word and
// what would have been right. Walks the command words down the subcommand tree.
bool reportUnknownCommand(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "amr";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    const auto subs = level->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty() || word.empty() || word.front() == '-') return false;
    CLI::App* next = nullptr;
    std::string known;
    for (CLI::App* sub : subs) {
      if (sub->get_name() == word) next = sub;
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (next == nullptr) {
      std::cerr << path << ": unknown command '" << word << "' (commands: " << known << "; see "
                << path << " --help)\n";
      return true;
    }
    level = next;
    path += " " + word;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"amrnav command-line tool"};
  app.require_subcommand(1);
  amr::cli::CommonOptions common;

  // amr launch FILE
  auto* launch = app.add_subcommand("launch", "start a graph of nodes from a launch file");
  std::string launch_file;
  double grace_s = -1.0;
  launch->add_option("file", launch_file, "launch file (YAML)")->required();
  launch->add_option("--grace", grace_s, "seconds between SIGTERM and SIGKILL at shutdown")
      ->check(amr::cli::numberIn(0.0, 3600.0));
  std::vector<std::string> launch_params;
  launch->add_option("-p,--param", launch_params,
                     "NODE:KEY:=VALUE, one node's parameter over the launch file's (repeatable)");

  // amr topic ...
  auto* topic = app.add_subcommand("topic", "inspect and publish topics");
  topic->require_subcommand(1);
  auto* list = topic->add_subcommand("list", "list topics seen through DDS discovery");
  bool show_types = false;
  list->add_flag("-t,--show-types", show_types, "print each topic's type");
  list->add_option("--wait", common.discovery_wait_s, "discovery time in seconds")
      ->check(amr::cli::numberIn(0.0, 3600.0));

  auto* echo = topic->add_subcommand("echo", "print messages of a topic");
  amr::cli::EchoOptions echo_opts;
  echo->add_option("topic", echo_opts.topic, "topic name")
      ->required()
      ->check(amr::cli::topicName());
  echo->add_flag("--once", echo_opts.once, "print one message and exit");
  echo->add_option("--count", echo_opts.count, "exit after this many messages (0: never)")
      ->check(amr::cli::wholeNumberIn(0, 1e12));
  echo->add_flag("--no-arr", echo_opts.no_arrays, "do not print array contents");
  echo->add_option("--max-items", echo_opts.max_items, "print at most this many array items")
      ->check(amr::cli::wholeNumberIn(0, 1e9));
  echo->add_option("--timeout", echo_opts.timeout_s, "give up after this many seconds (0: never)")
      ->check(amr::cli::numberIn(0.0, 1e6));

  auto* hz = topic->add_subcommand("hz", "measure the publishing rate of a topic");
  amr::cli::HzOptions hz_opts;
  hz->add_option("topic", hz_opts.topic, "topic name")->required()->check(amr::cli::topicName());
  hz->add_option("--window", hz_opts.window, "samples in the moving window")
      ->check(amr::cli::wholeNumberIn(2, 1e6));
  hz->add_option("--duration", hz_opts.duration_s, "stop after this many seconds (0: never)")
      ->check(amr::cli::numberIn(0.0, 1e6));

  auto* pub = topic->add_subcommand("pub", "publish a message given as YAML");
  amr::cli::PubOptions pub_opts;
  pub->add_option("topic", pub_opts.topic, "topic name")->required()->check(amr::cli::topicName());
  pub->add_option("type", pub_opts.type, "message type, e.g. geometry_msgs/msg/Twist")->required();
  pub->add_option("values", pub_opts.yaml, "message fields as YAML, e.g. '{linear: {x: 0.1}}'");
  pub->add_flag("--once", pub_opts.once, "publish once and exit");
  pub->add_option("-r,--rate", pub_opts.rate_hz, "publish rate in Hz")
      ->check(amr::cli::numberIn(0.001, 10000.0));
  pub->add_option("--times", pub_opts.times, "publish this many times and exit (0: until Ctrl-C)")
      ->check(amr::cli::wholeNumberIn(0, 1e12));

  auto* node = app.add_subcommand("node", "inspect nodes");
  node->require_subcommand(1);
  auto* node_list = node->add_subcommand("list", "list running nodes");
  node_list->add_option("--wait", common.discovery_wait_s, "discovery time in seconds")
      ->check(amr::cli::numberIn(0.0, 3600.0));

  auto* types = app.add_subcommand("types", "list the message types amrnav knows");

  auto* emulate = app.add_subcommand("emulate", "run a hardware emulator (software in the loop)");
  emulate->require_subcommand(1);
  const amr::cli::EmulatorCommand emulate_scout = amr::cli::addEmulateScout(*emulate);
  const amr::cli::EmulatorCommand emulate_rplidar = amr::cli::addEmulateRplidar(*emulate);

  auto* map = app.add_subcommand("map", "save maps");
  map->require_subcommand(1);
  amr::cli::MapSaveOptions map_save_opts;
  CLI::App* map_save = amr::cli::addMapSave(*map, map_save_opts);

  amr::cli::PlanOptions plan_opts;
  CLI::App* plan = amr::cli::addPlan(app, plan_opts);

  amr::cli::GoalOptions goal_opts;
  CLI::App* goal = amr::cli::addGoal(app, goal_opts);
  amr::cli::CancelOptions cancel_opts;
  CLI::App* cancel = amr::cli::addCancel(app, cancel_opts);

  if (reportUnknownCommand(app, argc, argv)) return 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  const std::filesystem::path exe_dir = std::filesystem::canonical("/proc/self/exe").parent_path();
  if (launch->parsed()) return amr::cli::runLaunch(launch_file, exe_dir, grace_s, launch_params);
  if (list->parsed()) return amr::cli::runTopicList(common, show_types);
  if (echo->parsed()) return amr::cli::runTopicEcho(common, echo_opts);
  if (hz->parsed()) return amr::cli::runTopicHz(common, hz_opts);
  if (pub->parsed()) return amr::cli::runTopicPub(common, pub_opts);
  if (node_list->parsed()) return amr::cli::runNodeList(common);
  if (types->parsed()) return amr::cli::runTypes();
  if (emulate_scout.app->parsed()) return emulate_scout.run();
  if (emulate_rplidar.app->parsed()) return emulate_rplidar.run();
  if (map_save->parsed()) return amr::cli::runMapSave(map_save_opts);
  if (plan->parsed()) return amr::cli::runPlan(plan_opts);
  if (goal->parsed()) return amr::cli::runGoal(goal_opts);
  if (cancel->parsed()) return amr::cli::runCancel(cancel_opts);
  return 2;
}
