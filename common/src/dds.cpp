#include "ama/dds/dds.hpp"

namespace ama::dds {
namespace detail {

dds_qos_t* make_qos(Profile p, const EndpointOptions& o) {
  dds_qos_t* q = dds_create_qos();
  switch (p) {
    case Profile::state:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Profile::stream:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Profile::command:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 16);
      break;
    case Profile::log:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      // The writer never blocks (keep-last) and keeps the last kLogDepth events both for readers
      // that have not acknowledged them yet (a link cut shorter than the lease) and for readers
      // that match again after one (durability service: replayed to late joiners).
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kLogDepth);
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, kLogDepth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
    case Profile::package:
      // Every sample of a burst reaches the reader (keep-last deep, so a writer never blocks the
      // vehicle); a late joiner gets only the latest (durability service keep-last 1).
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kPackageDepth);
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
  }
  if (!o.partition.empty()) dds_qset_partition1(q, o.partition.c_str());
  if (o.inbox > 0) {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    dds_qset_resource_limits(q, o.inbox, DDS_LENGTH_UNLIMITED, o.inbox);
  }
  return q;
}

std::string guid_text(const dds_guid_t& g) {
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned char b : g.v) {
    s.push_back(hex[b >> 4]);
    s.push_back(hex[b & 15]);
  }
  return s;
}

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) throw DdsError(what, e);
  return e;
}

}  // namespace detail

Participant::Participant(std::uint32_t domain) : domain_(domain) {
  entity_ = detail::Entity(detail::check(dds_create_participant(domain, nullptr, nullptr), "create participant"));
}

}  // namespace ama::dds
