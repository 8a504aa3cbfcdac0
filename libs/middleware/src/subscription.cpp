#include "amr/dds/subscription.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <array>

#include "amr/dds/error.hpp"
#include "qos_convert.hpp"
#include "topic.hpp"

namespace amr::dds {

namespace {
constexpr uint32_t kStatusMask = DDS_DATA_AVAILABLE_STATUS | DDS_LIVELINESS_CHANGED_STATUS |
                                 DDS_REQUESTED_DEADLINE_MISSED_STATUS |
                                 DDS_SUBSCRIPTION_MATCHED_STATUS;
constexpr std::size_t kTakeBatch = 16;
}  // namespace

SubscriptionBase::SubscriptionBase(Participant& participant, const dds_topic_descriptor* type,
                                   const std::string& dds_topic_name, const Qos& qos,
                                   RawCallback callback, SubscriptionEvents events)
    : topic_name_(dds_topic_name),
      qos_(qos),
      callback_(std::move(callback)),
      events_(std::move(events)) {
  topic_ = detail::createTopic(participant.handle(), type, dds_topic_name);
  detail::QosPtr q = detail::toCyclone(qos);
  const dds_entity_t r = dds_create_reader(participant.handle(), topic_.handle(), q.get(), nullptr);
  q.reset();
  reader_ = Entity(check(r, "cannot create reader for '" + dds_topic_name + "'"));
  check(dds_set_status_mask(reader_.handle(), kStatusMask),
        "cannot set status mask on '" + dds_topic_name + "'");
}

template <class Fn>
void SubscriptionBase::guarded(std::string_view callback, Fn&& fn) noexcept {
  // A throwing callback is a programming error; contain it here rather than crash a control
  // loop, and make it visible through the handler (the node logs it).
  try {
    fn();
  } catch (const std::exception& e) {
    reportError(callback, e.what());
  } catch (...) {
    reportError(callback, "unknown exception");
  }
}

void SubscriptionBase::reportError(std::string_view callback, std::string_view what) noexcept {
  ++callback_errors_;
  if (!error_handler_) return;
  try {
    error_handler_(*this, callback, what);
  } catch (...) {
  }
}

void SubscriptionBase::process() {
  dispatchStatus();
  takeSamples();
}

void SubscriptionBase::dispatchStatus() {
  uint32_t status = 0;
  if (dds_take_status(reader_.handle(), &status,
                      kStatusMask & ~static_cast<uint32_t>(DDS_DATA_AVAILABLE_STATUS)) < 0) {
    return;
  }
  if (status & DDS_LIVELINESS_CHANGED_STATUS) {
    dds_liveliness_changed_status_t st{};
    if (dds_get_liveliness_changed_status(reader_.handle(), &st) == DDS_RETCODE_OK &&
        events_.on_liveliness_changed) {
      guarded("liveliness event callback", [&] {
        events_.on_liveliness_changed(LivelinessChanged{
            static_cast<int32_t>(st.alive_count), static_cast<int32_t>(st.not_alive_count),
            st.alive_count_change, st.not_alive_count_change});
      });
    }
  }
  if (status & DDS_REQUESTED_DEADLINE_MISSED_STATUS) {
    dds_requested_deadline_missed_status_t st{};
    if (dds_get_requested_deadline_missed_status(reader_.handle(), &st) == DDS_RETCODE_OK &&
        events_.on_deadline_missed) {
      guarded("deadline event callback", [&] {
        events_.on_deadline_missed(DeadlineMissed{st.total_count, st.total_count_change});
      });
    }
  }
  if (status & DDS_SUBSCRIPTION_MATCHED_STATUS) {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_.handle(), &st) == DDS_RETCODE_OK &&
        events_.on_matched) {
      guarded("matched event callback", [&] {
        events_.on_matched(MatchedChanged{st.current_count, st.current_count_change});
      });
    }
  }
}

void SubscriptionBase::takeSamples() {
  std::array<void*, kTakeBatch> samples{};
  std::array<dds_sample_info_t, kTakeBatch> infos{};
  while (true) {
    samples.fill(nullptr);  // null first element: Cyclone loans the samples
    const dds_return_t n =
        dds_take(reader_.handle(), samples.data(), infos.data(), kTakeBatch, kTakeBatch);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto& si = infos[static_cast<std::size_t>(i)];
      if (!si.valid_data) continue;  // instance state change only
      ++samples_received_;
      if (callback_) {
        guarded("subscription callback", [&] {
          callback_(samples[static_cast<std::size_t>(i)],
                    SampleInfo{si.source_timestamp, si.publication_handle});
        });
      }
    }
    (void)dds_return_loan(reader_.handle(), samples.data(), n);
    if (static_cast<std::size_t>(n) < kTakeBatch) return;
  }
}

SerializedSubscription::SerializedSubscription(Participant& participant,
                                               const dds_topic_descriptor* type,
                                               const std::string& dds_topic_name, const Qos& qos,
                                               Callback callback)
    : callback_(std::move(callback)) {
  topic_ = detail::createTopic(participant.handle(), type, dds_topic_name);
  detail::QosPtr q = detail::toCyclone(qos);
  const dds_entity_t r = dds_create_reader(participant.handle(), topic_.handle(), q.get(), nullptr);
  q.reset();
  reader_ = Entity(check(r, "cannot create reader for '" + dds_topic_name + "'"));
  check(dds_set_status_mask(reader_.handle(), DDS_DATA_AVAILABLE_STATUS),
        "cannot set status mask on '" + dds_topic_name + "'");
}

void SerializedSubscription::process() {
  while (true) {
    ddsi_serdata* data = nullptr;
    dds_sample_info_t si{};
    const dds_return_t n = dds_takecdr(reader_.handle(), &data, 1, &si, DDS_ANY_STATE);
    if (n <= 0) return;
    if (si.valid_data && data != nullptr) {
      const uint32_t size = ddsi_serdata_size(data);
      buffer_.resize(size);
      ddsi_serdata_to_ser(data, 0, size, buffer_.data());
      ++samples_received_;
      if (callback_) {
        try {
          callback_(std::span<const uint8_t>(buffer_.data(), size),
                    SampleInfo{si.source_timestamp, si.publication_handle});
        } catch (...) {
          ++callback_errors_;
        }
      }
    }
    if (data != nullptr) ddsi_serdata_unref(data);
  }
}

uint32_t SubscriptionBase::publisherCount() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_.handle(), &st) != DDS_RETCODE_OK) return 0;
  return st.current_count;
}

}  // namespace amr::dds
