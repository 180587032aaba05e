#pragma once
/// A small RAII layer over the Cyclone DDS C API. No raw entity handle leaves this header:
/// participants, topics, readers and writers are move-only owners; errors throw DdsError.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace ama::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t code)
      : std::runtime_error(what + ": " + dds_strretcode(code)), code_(code) {}
  [[nodiscard]] dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

/// QoS profiles named for their use.
enum class Profile {
  state,    ///< reliable, transient-local, keep-last 1 per instance: latest value, replayed to late joiners
  stream,   ///< best effort, volatile, keep-last 1: telemetry
  command,  ///< reliable, volatile, keep-last 16: commands and their acks
  log,      ///< reliable, transient-local, keep-last kLogDepth, replayed (all kLogDepth) to late joiners: event logs
  package,  ///< reliable, transient-local, keep-last kPackageDepth (a burst is kept), the latest replayed
            ///< to late joiners: packages and their acks
};

/// Events a vehicle keeps for the ground: a reader that (re)joins gets the last kLogDepth of them.
inline constexpr std::int32_t kLogDepth = 4096;
/// Packages (or acks) one writer keeps until every reader has them: a burst of up to this many.
inline constexpr std::int32_t kPackageDepth = 256;

/// Where and how one reader or writer is created. `partition` places it in that DDS partition
/// (empty: the default partition); DDS Security permissions name partitions, so per-vehicle
/// partitions let them say which vehicle an identity may speak for. `inbox` (readers): keep every
/// sample, up to `inbox` of them, instead of the profile's history, so that samples of one
/// writer never replace another's before the application sees them.
struct EndpointOptions {
  std::string partition;
  std::int32_t inbox = 0;
};

namespace detail {
dds_qos_t* make_qos(Profile p, const EndpointOptions& o = {});  // caller deletes with dds_delete_qos
dds_entity_t check(dds_entity_t e, const char* what);
std::string guid_text(const dds_guid_t& g);

/// Owns one entity handle; deleting it deletes its children too.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : handle_(h) {}
  Entity(Entity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { reset(); }
  void reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }
  [[nodiscard]] dds_entity_t handle() const { return handle_; }

 private:
  dds_entity_t handle_ = 0;
};
}  // namespace detail

/// A domain participant. `domain` selects the DDS domain (one per fleet).
class Participant {
 public:
  explicit Participant(std::uint32_t domain = 0);
  [[nodiscard]] std::uint32_t domain() const { return domain_; }

 private:
  template <class T>
  friend class Topic;
  template <class T>
  friend class Writer;
  template <class T>
  friend class Reader;
  detail::Entity entity_;
  std::uint32_t domain_;
};

/// A typed topic; T is an idlc-generated struct, `desc` its descriptor (e.g. ama_wire_Command_desc).
template <class T>
class Topic {
 public:
  Topic(Participant& p, const std::string& name, const dds_topic_descriptor_t& desc, Profile profile)
      : profile_(profile) {
    dds_qos_t* q = detail::make_qos(profile);
    const dds_entity_t t = dds_create_topic(p.entity_.handle(), &desc, name.c_str(), q, nullptr);
    dds_delete_qos(q);
    entity_ = detail::Entity(detail::check(t, ("create topic " + name).c_str()));
    participant_ = p.entity_.handle();
  }
  [[nodiscard]] Profile profile() const { return profile_; }

 private:
  template <class U>
  friend class Writer;
  template <class U>
  friend class Reader;
  detail::Entity entity_;
  dds_entity_t participant_ = 0;
  Profile profile_;
};

template <class T>
class Writer {
 public:
  explicit Writer(Topic<T>& topic, const EndpointOptions& options = {}) {
    dds_qos_t* q = detail::make_qos(topic.profile_, options);
    const dds_entity_t w = dds_create_writer(topic.participant_, topic.entity_.handle(), q, nullptr);
    dds_delete_qos(q);
    entity_ = detail::Entity(detail::check(w, "create writer"));
  }
  void write(const T& sample) {
    const dds_return_t rc = dds_write(entity_.handle(), &sample);
    if (rc < 0) throw DdsError("write", rc);
  }
  /// Number of readers currently matched.
  [[nodiscard]] std::uint32_t matched_readers() const {
    dds_publication_matched_status_t st{};
    const dds_return_t rc = dds_get_publication_matched_status(entity_.handle(), &st);
    if (rc < 0) throw DdsError("publication matched status", rc);
    return st.current_count;
  }
  /// Waits until at least `n` readers match; false on timeout.
  bool wait_for_readers(std::uint32_t n, std::chrono::milliseconds timeout) const;

 private:
  detail::Entity entity_;
};

/// Who published a sample: the publishing participant's GUID.
struct Publisher {
  std::string participant;
};

template <class T>
class Reader {
 public:
  explicit Reader(Topic<T>& topic, const EndpointOptions& options = {}) {
    dds_qos_t* q = detail::make_qos(topic.profile_, options);
    const dds_entity_t r = dds_create_reader(topic.participant_, topic.entity_.handle(), q, nullptr);
    dds_delete_qos(q);
    entity_ = detail::Entity(detail::check(r, "create reader"));
    const dds_entity_t ws = dds_create_waitset(topic.participant_);
    waitset_ = detail::Entity(detail::check(ws, "create waitset"));
    const dds_entity_t cond = dds_create_readcondition(entity_.handle(), DDS_ANY_STATE);
    condition_ = detail::check(cond, "create read condition");
    const dds_return_t rc = dds_waitset_attach(waitset_.handle(), condition_, 0);
    if (rc < 0) throw DdsError("attach read condition", rc);
  }
  Reader(Reader&&) noexcept = default;
  Reader& operator=(Reader&&) noexcept = default;
  ~Reader() = default;

  /// Waits until a sample is available or the timeout passes; true when data is there.
  bool wait(std::chrono::milliseconds timeout) {
    dds_attach_t xs[1];
    const dds_return_t n = dds_waitset_wait(waitset_.handle(), xs, 1, DDS_MSECS(timeout.count()));
    if (n < 0) throw DdsError("waitset wait", n);
    return n > 0;
  }

  /// Takes up to `max` samples, calling fn(const T&) for each valid one. Returns how many were taken.
  template <class Fn>
  std::size_t take(Fn&& fn, std::size_t max = 16) {
    return take_from(fn, max);
  }

  /// As take, calling fn(const T&, Publisher) with the participant that published each sample.
  template <class Fn>
  std::size_t take_from(Fn&& fn, std::size_t max = 16) {
    constexpr std::size_t kBatch = 16;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    std::size_t total = 0;
    while (total < max) {
      const dds_return_t n = dds_take(entity_.handle(), samples, infos, kBatch, kBatch);
      if (n < 0) throw DdsError("take", n);
      if (n == 0) break;
      struct Loan {
        dds_entity_t r;
        void** s;
        dds_return_t n;
        ~Loan() { dds_return_loan(r, s, n); }
      } loan{entity_.handle(), samples, n};
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        if constexpr (std::is_invocable_v<Fn&, const T&>)
          fn(*static_cast<const T*>(samples[i]));
        else
          fn(*static_cast<const T*>(samples[i]), publisher_of(infos[i].publication_handle));
      }
      total += static_cast<std::size_t>(n);
    }
    return total;
  }

  /// Number of writers currently matched.
  [[nodiscard]] std::uint32_t matched_writers() const {
    dds_subscription_matched_status_t st{};
    const dds_return_t rc = dds_get_subscription_matched_status(entity_.handle(), &st);
    if (rc < 0) throw DdsError("subscription matched status", rc);
    return st.current_count;
  }

 private:
  // The participant (GUID, as hex) of the writer behind `handle`; empty when it is gone.
  Publisher publisher_of(dds_instance_handle_t handle) const {
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(entity_.handle(), handle);
    if (ep == nullptr) return {};
    Publisher p{detail::guid_text(ep->participant_key)};
    dds_builtintopic_free_endpoint(ep);
    return p;
  }
  detail::Entity entity_;
  detail::Entity waitset_;
  dds_entity_t condition_ = 0;  // owned by the reader entity
};

template <class T>
bool Writer<T>::wait_for_readers(std::uint32_t n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (matched_readers() < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    dds_sleepfor(DDS_MSECS(10));
  }
  return true;
}

}  // namespace ama::dds
