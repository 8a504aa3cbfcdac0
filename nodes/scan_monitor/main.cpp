// amr_scan_monitor: watches a scan topic and reports its rate, nearest return and staleness on
// /diagnostics, once per second. A stale or silent scan is a status value, not an error.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/run_node.hpp"

namespace {

class ScanMonitor {
 public:
  struct Params {
    std::string scan_topic = "scan_front";
    double stale_after_s = 0.5;
    std::vector<std::string> validate() const { return {}; }
  };

  static void declareParams(amr::params::Registry& r, Params& p) {
    r.declare("scan_topic", p.scan_topic, {.description = "scan topic to watch"});
    r.declare("stale_after_s", p.stale_after_s,
              {.description = "report STALE when no scan came for this long",
               .unit = "s",
               .min = 0.05,
               .max = 60.0});
  }

  ScanMonitor(amr::Node& node, const Params& p) : node_(node), p_(p) {
    name_ = node.resolveTopic(p.scan_topic);
    sub_ = node.createSubscription<amr::msg::LaserScan>(
        p.scan_topic, amr::topics::kScanFront.qos.reader,
        [this](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) { onScan(s); });
    diag_pub_ = node.createPublisher(amr::topics::kDiagnostics);
    node.createTimer(std::chrono::seconds(1), [this] { report(); });
  }

 private:
  void onScan(const amr::msg::LaserScan& s) {
    ++window_count_;
    last_ns_ = node_.nowNs();
    nearest_m_ = INFINITY;
    for (float r : amr::dds::view(s.ranges)) {
      if (std::isfinite(r) && r >= s.range_min && r <= s.range_max)
        nearest_m_ = std::min(nearest_m_, r);
    }
  }

  void report() {
    const double age_s =
        last_ns_ == 0 ? INFINITY : 1e-9 * static_cast<double>(node_.nowNs() - last_ns_);
    const bool stale = age_s > p_.stale_after_s;
    const std::string rate = std::to_string(window_count_);
    const std::string nearest = std::isfinite(nearest_m_) ? std::to_string(nearest_m_) : "none";
    std::string hw = "scan_monitor";
    std::string name = "scan " + name_;
    std::string message = stale ? "no recent scan" : "ok";
    std::string k_rate = "rate_hz", k_near = "nearest_m";
    amr::msg::KeyValue kv[2]{};
    amr::dds::borrow(kv[0].key, k_rate);
    amr::dds::borrow(kv[0].value, rate);
    amr::dds::borrow(kv[1].key, k_near);
    amr::dds::borrow(kv[1].value, nearest);
    amr::msg::DiagnosticStatus st{};
    st.level = stale ? amr::msg::DiagnosticStatusConstants::STALE
                     : amr::msg::DiagnosticStatusConstants::OK;
    amr::dds::borrow(st.name, name);
    amr::dds::borrow(st.message, message);
    amr::dds::borrow(st.hardware_id, hw);
    amr::dds::borrow(st.values, kv, 2);
    amr::msg::DiagnosticArray arr{};
    arr.header.stamp = node_.now();
    amr::dds::borrow(arr.status, &st, 1);
    diag_pub_->publish(arr);
    node_.log().info("{}: {} scans/s, nearest {} m{}", name_, window_count_, nearest,
                     stale ? " (STALE)" : "");
    window_count_ = 0;
  }

  amr::Node& node_;
  Params p_;
  std::string name_;
  uint64_t window_count_ = 0;
  int64_t last_ns_ = 0;
  float nearest_m_ = INFINITY;
  std::shared_ptr<amr::dds::Subscription<amr::msg::LaserScan>> sub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::DiagnosticArray>> diag_pub_;
};

}  // namespace

int main(int argc, char** argv) {
  return amr::runNode<ScanMonitor>(
      argc, argv, "scan_monitor", "reports a scan topic's rate and nearest return on /diagnostics");
}
