#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace amr {
class Node;
}

namespace amr::cli {

// The CLI's hidden node on ROS_DOMAIN_ID (default domain when unset).
std::unique_ptr<Node> makeCliNode();

struct CommonOptions {
  double discovery_wait_s = 1.5;
};

struct EchoOptions {
  std::string topic;
  bool once = false;
  uint64_t count = 0;
  bool no_arrays = false;
  std::size_t max_items = 0;
  double timeout_s = 0.0;
};

struct HzOptions {
  std::string topic;
  std::size_t window = 1000;
  double duration_s = 0.0;
};

struct PubOptions {
  std::string topic;
  std::string type;
  std::string yaml = "{}";
  bool once = false;
  double rate_hz = 1.0;
  uint64_t times = 0;
};

// params: "NODE:KEY:=VALUE" overrides (launch::applyParameterOverride).
int runLaunch(const std::string& file, const std::filesystem::path& exe_dir, double grace_s,
              const std::vector<std::string>& params);
int runTopicList(const CommonOptions& common, bool show_types);
int runTopicEcho(const CommonOptions& common, const EchoOptions& options);
int runTopicHz(const CommonOptions& common, const HzOptions& options);
int runTopicPub(const CommonOptions& common, const PubOptions& options);
int runNodeList(const CommonOptions& common);
int runTypes();

}  // namespace amr::cli
