// A small node used by the middleware tests as a separate process: publishes or checks a known
// LaserScan, a latched OccupancyGrid or a command stream. Exit codes: 0 ok, 3 content mismatch,
// 4 timeout.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/run_node.hpp"
#include "amr/runtime/time.hpp"
#include "peer_data.hpp"

namespace {

using namespace std::chrono_literals;

class TestPeer {
 public:
  struct Params {
    std::string mode = "scan-pub";
    std::string topic = "test_scan";
    double rate_hz = 20.0;
    double timeout_s = 20.0;
    double shutdown_hang_s = 0.0;  // a stuck shutdown, for the second-signal test
    std::vector<std::string> validate() const {
      std::vector<std::string> errors;
      if (mode != "scan-pub" && mode != "scan-sub" && mode != "grid-pub" && mode != "grid-sub" &&
          mode != "cmd-pub") {
        errors.push_back("mode must be scan-pub, scan-sub, grid-pub, grid-sub or cmd-pub");
      }
      return errors;
    }
  };

  static void declareParams(amr::params::Registry& r, Params& p) {
    r.declare("mode", p.mode, {.description = "what this peer does"});
    r.declare("topic", p.topic, {.description = "topic name"});
    r.declare("rate_hz", p.rate_hz,
              {.description = "publish rate", .unit = "Hz", .min = 0.1, .max = 1000.0});
    r.declare("timeout_s", p.timeout_s,
              {.description = "give up after", .unit = "s", .min = 0.1, .max = 600.0});
    r.declare("shutdown_hang_s", p.shutdown_hang_s,
              {.description = "sleep this long when shutting down",
               .unit = "s",
               .min = 0.0,
               .max = 600.0});
  }

  TestPeer(amr::Node& node, const Params& p) : node_(node), params_(p) {
    const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / p.rate_hz));
    if (p.mode == "scan-pub") {
      scan_pub_ = node.createPublisher<amr::msg::LaserScan>(p.topic, amr::dds::qos::state(10));
      node.createTimer(period, [this] { publishScan(); });
    } else if (p.mode == "scan-sub") {
      scan_sub_ = node.createSubscription<amr::msg::LaserScan>(
          p.topic, amr::dds::qos::state(10),
          [this](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) { checkScan(s); });
    } else if (p.mode == "grid-pub") {
      grid_pub_ = node.createPublisher<amr::msg::OccupancyGrid>(p.topic, amr::dds::qos::latched());
      amr::test::GridData grid;
      amr::msg::OccupancyGrid m = grid.message();
      grid_pub_->publish(m);
      node.log().info("grid published");
    } else if (p.mode == "grid-sub") {
      grid_sub_ = node.createSubscription<amr::msg::OccupancyGrid>(
          p.topic, amr::dds::qos::latched(),
          [this](const amr::msg::OccupancyGrid& g, const amr::dds::SampleInfo&) {
            finish(amr::test::GridData::check(g) ? 0 : 3);
          });
    } else if (p.mode == "cmd-pub") {
      // The command QoS of the catalogue (liveliness lease), on the test's own topic name.
      cmd_pub_ = node.createPublisher<amr::msg::Twist>(p.topic, amr::topics::kCmdVel.qos.writer);
      node.createTimer(period, [this] {
        amr::msg::Twist t{};
        t.linear.x = 0.1;
        cmd_pub_->publish(t);
      });
    }
    if (p.mode == "scan-sub" || p.mode == "grid-sub") {
      node.createTimer(std::chrono::nanoseconds(static_cast<int64_t>(p.timeout_s * 1e9)), [this] {
        node_.log().error("timeout waiting for {}", params_.topic);
        finish(4);
      });
    }
  }
  ~TestPeer() {
    if (params_.shutdown_hang_s > 0.0) {
      node_.log().info("shutdown hangs for {} s", params_.shutdown_hang_s);
      std::this_thread::sleep_for(std::chrono::duration<double>(params_.shutdown_hang_s));
    }
  }
  TestPeer(const TestPeer&) = delete;
  TestPeer& operator=(const TestPeer&) = delete;

 private:
  void publishScan() {
    amr::msg::LaserScan m = scan_.message(seq_++);
    scan_pub_->publish(m);
  }

  void checkScan(const amr::msg::LaserScan& s) {
    const auto mismatch = amr::test::ScanData::check(s);
    if (!mismatch.empty()) node_.log().error("scan mismatch: {}", mismatch);
    finish(mismatch.empty() ? 0 : 3);
  }

  void finish(int code) {
    if (done_) return;
    done_ = true;
    node_.log().info("finished with {}", code);
    std::fflush(nullptr);
    std::_Exit(code);  // the exit code is the test's verdict
  }

  amr::Node& node_;
  Params params_;
  amr::test::ScanData scan_;
  uint32_t seq_ = 0;
  bool done_ = false;
  std::shared_ptr<amr::dds::Publisher<amr::msg::LaserScan>> scan_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::LaserScan>> scan_sub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::OccupancyGrid>> grid_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::OccupancyGrid>> grid_sub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Twist>> cmd_pub_;
};

}  // namespace

int main(int argc, char** argv) {
  return amr::runNode<TestPeer>(argc, argv, "test_peer", "middleware test peer");
}
