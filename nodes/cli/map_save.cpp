#include "map_save.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/maps/map_io.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/topics.hpp"
#include "cli_commands.hpp"
#include "cli_validate.hpp"

namespace amr::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<int> g_stop_signal{0};

void installStopHandler() {
  struct sigaction sa {};
  sa.sa_handler = [](int sig) { g_stop_signal.store(sig); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// The message's float resolution as the decimal it was meant to be (0.05f -> 0.05, not
// 0.0500000007), so the YAML says what map_server was given.
double shortestDecimal(float value) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::strtod(std::string(buf, res.ptr).c_str(), nullptr);
}

// The CLI's one conversion: nav_msgs/OccupancyGrid -> amr::maps::OccupancyGrid (yaw only: a map
// origin with roll or pitch has no meaning in map_server's YAML).
maps::OccupancyGrid toGrid(const msg::OccupancyGrid& m) {
  maps::OccupancyGrid g;
  g.resolution_m = shortestDecimal(m.info.resolution);
  g.width = m.info.width;
  g.height = m.info.height;
  const auto& q = m.info.origin.orientation;
  g.origin = maps::Pose{m.info.origin.position.x, m.info.origin.position.y,
                        geometry::yawFromQuaternion(Eigen::Quaterniond(q.w, q.x, q.y, q.z))};
  const auto data = dds::view(m.data);
  g.data.assign(data.begin(), data.end());
  return g;
}

// Problems that make a received map unsavable; empty when fine.
std::string gridProblem(const maps::OccupancyGrid& g) {
  for (const auto& p : g.validate())
    return p;
  for (const std::int8_t v : g.data) {
    if (v != maps::OccupancyGrid::kUnknown && (v < 0 || v > 100))
      return "a cell value " + std::to_string(v) + " outside 0..100 and -1";
  }
  return {};
}

}  // namespace

CLI::App* addMapSave(CLI::App& map, MapSaveOptions& options) {
  CLI::App* save = map.add_subcommand(
      "save", "write the current map as NAME.yaml + NAME.pgm (Nav2 map_server format)");
  save->add_option("name", options.name, "output path without extension, e.g. maps/floor2")
      ->required()
      ->check([](const std::string& text) -> std::string {
        if (text.empty() || text.back() == '/') return "'" + text + "' names no file";
        return {};
      });
  save->add_option("--topic", options.topic, "map topic (nav_msgs/msg/OccupancyGrid, latched)")
      ->check(topicName());
  save->add_option("--timeout", options.timeout_s,
                   "give up when no map arrived within this many seconds (0: never)")
      ->check(numberIn(0.0, 1e6));
  save->add_flag("-f,--force", options.force, "overwrite NAME.yaml / NAME.pgm if they exist");
  return save;
}

int runMapSave(const MapSaveOptions& options) {
  namespace fs = std::filesystem;
  // "floor.yaml" and "floor.pgm" mean "floor", as the user surely meant.
  fs::path base(options.name);
  if (base.extension() == ".yaml" || base.extension() == ".pgm") base.replace_extension();
  const fs::path yaml = fs::path(base.string() + ".yaml");
  const fs::path pgm = fs::path(base.string() + ".pgm");
  // Everything the user can fix is checked before waiting for the map.
  for (const fs::path& p : {yaml, pgm}) {
    std::error_code ec;
    const auto status = fs::symlink_status(p, ec);
    if (fs::exists(status) && !options.force) {
      std::cerr << "amr map save: " << p.string() << " exists (--force overwrites it)\n";
      return 2;
    }
    if (fs::exists(status) && !fs::is_regular_file(status)) {
      std::cerr << "amr map save: " << p.string() << " exists and is not a regular file\n";
      return 2;
    }
  }
  const fs::path dir = base.has_parent_path() ? base.parent_path() : fs::path(".");
  if (std::error_code ec; !fs::is_directory(dir, ec)) {
    std::cerr << "amr map save: no directory " << dir.string() << "\n";
    return 2;
  }

  installStopHandler();
  const auto node_ptr = makeCliNode();
  Node& node = *node_ptr;
  const std::string topic = options.topic.front() == '/' ? options.topic : "/" + options.topic;
  std::optional<maps::OccupancyGrid> received;
  // Reliable, transient local: a map published before we started still arrives.
  auto sub = node.createSubscription<msg::OccupancyGrid>(
      topic, topics::kMap.qos.reader, [&](const msg::OccupancyGrid& m, const dds::SampleInfo&) {
        if (!received) received = toGrid(m);
      });
  std::cerr << "amr map save: waiting for a map on " << topic << "\n";
  const auto start = Clock::now();
  const auto elapsed_s = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  while (!received && g_stop_signal.load() == 0) {
    if (options.timeout_s > 0.0 && elapsed_s() >= options.timeout_s) {
      std::fprintf(stderr, "amr map save: no map on %s within %.1f s\n", topic.c_str(),
                   elapsed_s());
      return 1;
    }
    node.spinOnce(50ms);
  }
  if (!received) return 128 + g_stop_signal.load();

  if (const std::string problem = gridProblem(*received); !problem.empty()) {
    std::cerr << "amr map save: the map on " << topic << " cannot be saved: " << problem << "\n";
    return 1;
  }
  maps::SaveParams params;
  params.mode = maps::MapMode::kTrinary;
  params.occupied_thresh = 0.65;
  // ROS 1 map_saver's value, as the shipped maps: below the unknown grey's occ (50/255), so
  // unknown cells reload as unknown (Nav2's 0.25 would turn them free).
  params.free_thresh = 0.196;
  try {
    const auto files = maps::saveMap(*received, base, params);
    std::cout << "wrote " << files.yaml_path.string() << " and " << files.image_path.string()
              << " (" << received->width << " x " << received->height << " cells, "
              << received->resolution_m << " m/cell)\n";
  } catch (const maps::MapError& e) {
    std::cerr << "amr map save: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace amr::cli
