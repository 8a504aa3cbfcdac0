// Typed DataReader. The callback gets a const view of a loaned sample: no copy of large
// sequences on the hot path. Samples are delivered by process(), called by an executor when
// the reader's status condition triggers in a WaitSet.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amr/dds/entity.hpp"
#include "amr/dds/participant.hpp"
#include "amr/dds/qos.hpp"
#include "amr/dds/type_support.hpp"

namespace amr::dds {

struct SampleInfo {
  int64_t source_timestamp_ns = 0;  // writer's clock (CLOCK_REALTIME)
  uint64_t publication_handle = 0;  // identifies the writer
};

struct LivelinessChanged {
  int32_t alive_count = 0;
  int32_t not_alive_count = 0;
  int32_t alive_count_change = 0;
  int32_t not_alive_count_change = 0;
};

struct DeadlineMissed {
  uint32_t total_count = 0;
  int32_t total_count_change = 0;
};

struct MatchedChanged {
  uint32_t current_count = 0;
  int32_t current_count_change = 0;
};

struct SubscriptionEvents {
  std::function<void(const LivelinessChanged&)> on_liveliness_changed;  // e.g. publisher lost
  std::function<void(const DeadlineMissed&)> on_deadline_missed;
  std::function<void(const MatchedChanged&)> on_matched;
};

// Something an executor can wait on: its handle goes into a WaitSet, process() runs when it
// triggers.
class Waitable {
 public:
  virtual ~Waitable() = default;
  virtual EntityHandle waitHandle() const = 0;
  virtual void process() = 0;
};

class SubscriptionBase : public Waitable {
 public:
  using RawCallback = std::function<void(const void* sample, const SampleInfo& info)>;
  // Told about each callback that threw, after it was counted: `callback` is "subscription
  // callback" (data) or "liveliness|deadline|matched event callback", `what` the exception's
  // what() or "unknown exception". Runs on the thread that calls process(); what it throws is
  // ignored.
  using ErrorHandler = std::function<void(const SubscriptionBase& subscription,
                                          std::string_view callback, std::string_view what)>;
  SubscriptionBase(Participant& participant, const dds_topic_descriptor* type,
                   const std::string& dds_topic_name, const Qos& qos, RawCallback callback,
                   SubscriptionEvents events = {});
  SubscriptionBase(const SubscriptionBase&) = delete;
  SubscriptionBase& operator=(const SubscriptionBase&) = delete;

  EntityHandle waitHandle() const override { return reader_.handle(); }
  // Dispatches pending status events, then every available sample. Never throws.
  void process() override;

  uint32_t publisherCount() const;
  uint64_t samplesReceived() const { return samples_received_; }
  // Callbacks (data and events) that threw anything: counted, reported to the error handler
  // and contained, never propagated into the executor.
  uint64_t callbackErrors() const { return callback_errors_; }
  void setErrorHandler(ErrorHandler handler) { error_handler_ = std::move(handler); }
  const std::string& topicName() const { return topic_name_; }
  const Qos& qos() const { return qos_; }

 private:
  void dispatchStatus();
  void takeSamples();
  template <class Fn>
  void guarded(std::string_view callback, Fn&& fn) noexcept;
  void reportError(std::string_view callback, std::string_view what) noexcept;

  std::string topic_name_;
  Qos qos_;
  RawCallback callback_;
  SubscriptionEvents events_;
  ErrorHandler error_handler_;
  Entity topic_;
  Entity reader_;
  uint64_t samples_received_ = 0;
  uint64_t callback_errors_ = 0;
};

// Delivers samples as their serialized CDR bytes (encapsulation header included), exactly as
// they travelled: for recording and for checking the wire format.
class SerializedSubscription : public Waitable {
 public:
  using Callback = std::function<void(std::span<const uint8_t> cdr, const SampleInfo& info)>;
  SerializedSubscription(Participant& participant, const dds_topic_descriptor* type,
                         const std::string& dds_topic_name, const Qos& qos, Callback callback);
  EntityHandle waitHandle() const override { return reader_.handle(); }
  void process() override;
  uint64_t samplesReceived() const { return samples_received_; }
  uint64_t callbackErrors() const { return callback_errors_; }  // contained, never propagated

 private:
  Callback callback_;
  Entity topic_;
  Entity reader_;
  std::vector<uint8_t> buffer_;
  uint64_t samples_received_ = 0;
  uint64_t callback_errors_ = 0;
};

template <DdsMessage T>
class Subscription : public SubscriptionBase {
 public:
  using Message = T;
  using Callback = std::function<void(const T&, const SampleInfo&)>;
  Subscription(Participant& participant, const std::string& dds_topic_name, const Qos& qos,
               Callback callback, SubscriptionEvents events = {})
      : SubscriptionBase(
            participant, TypeSupport<T>::descriptor(), dds_topic_name, qos,
            [cb = std::move(callback)](const void* sample, const SampleInfo& info) {
              cb(*static_cast<const T*>(sample), info);
            },
            std::move(events)) {}
};

}  // namespace amr::dds
