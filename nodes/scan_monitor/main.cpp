// amr_scan_monitor: watches a scan topic and reports its rate, nearest return and staleness on
// /diagnostics, once per diagnostics_period_s. A stale or silent scan is a status value, not an
// error.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/run_node.hpp"

namespace {

class ScanMonitor {
 public:
  struct Params {
    std::string scan_topic = "scan_front";
    double stale_after_s = 0.5;
    double diagnostics_period_s = amr::kDefaultDiagnosticsPeriodS;
    std::vector<std::string> validate() const { return {}; }
  };

  static void declareParams(amr::params::Registry& r, Params& p) {
    r.declare("scan_topic", p.scan_topic, {.description = "scan topic to watch"});
    r.declare("stale_after_s", p.stale_after_s,
              {.description = "report STALE when no scan came for this long",
               .unit = "s",
               .min = 0.05,
               .max = 60.0});
    amr::declareDiagnosticsPeriod(r, p.diagnostics_period_s);
  }

  ScanMonitor(amr::Node& node, const Params& p)
      : node_(node), p_(p), diagnostics_(node, p.diagnostics_period_s, "scan_monitor") {
    name_ = node.resolveTopic(p.scan_topic);
    sub_ = node.createSubscription<amr::msg::LaserScan>(
        p.scan_topic, amr::topics::kScanFront.qos.reader,
        [this](const amr::msg::LaserScan& s, const amr::dds::SampleInfo&) { onScan(s); });
    // Status "<node>: /scan_front".
    diagnostics_.add(name_, [this](amr::DiagnosticStatusBuilder& s) { report(s); });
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

  void report(amr::DiagnosticStatusBuilder& st) {
    const double age_s =
        last_ns_ == 0 ? INFINITY : 1e-9 * static_cast<double>(node_.nowNs() - last_ns_);
    const bool stale = age_s > p_.stale_after_s;
    const double rate_hz = static_cast<double>(window_count_) / p_.diagnostics_period_s;
    if (stale) {
      st.summary(amr::DiagnosticLevel::Stale, "no recent scan");
    } else {
      st.summary(amr::DiagnosticLevel::Ok, "ok");
    }
    st.add("rate_hz", rate_hz);
    if (std::isfinite(nearest_m_)) {
      st.add("nearest_m", nearest_m_);
    } else {
      st.add("nearest_m", "none");
    }
    node_.log().info("{}: {} scans/s, nearest {} m{}", name_, amr::formatDiagnosticValue(rate_hz),
                     *st.find("nearest_m"), stale ? " (STALE)" : "");
    window_count_ = 0;
  }

  amr::Node& node_;
  Params p_;
  std::string name_;
  uint64_t window_count_ = 0;
  int64_t last_ns_ = 0;
  float nearest_m_ = INFINITY;
  std::shared_ptr<amr::dds::Subscription<amr::msg::LaserScan>> sub_;
  amr::DiagnosticsUpdater diagnostics_;
};

}  // namespace

int main(int argc, char** argv) {
  return amr::runNode<ScanMonitor>(
      argc, argv, "scan_monitor", "reports a scan topic's rate and nearest return on /diagnostics");
}
