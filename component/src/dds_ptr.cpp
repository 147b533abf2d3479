#include "sngnn2d/component/dds_ptr.hpp"

#include <fastdds/dds/core/policy/QosPolicies.hpp>

namespace sngnn2d::component {

void ParticipantDeleter::operator()(dds::DomainParticipant* p) const noexcept {
  if (p == nullptr) return;
  p->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

void PublisherDeleter::operator()(dds::Publisher* p) const noexcept {
  if (p != nullptr) const_cast<dds::DomainParticipant*>(p->get_participant())->delete_publisher(p);
}

void SubscriberDeleter::operator()(dds::Subscriber* s) const noexcept {
  if (s != nullptr) const_cast<dds::DomainParticipant*>(s->get_participant())->delete_subscriber(s);
}

void TopicDeleter::operator()(dds::Topic* t) const noexcept {
  if (t != nullptr && owned) t->get_participant()->delete_topic(t);
}

void WriterDeleter::operator()(dds::DataWriter* w) const noexcept {
  if (w == nullptr) return;
  w->set_listener(nullptr);
  const_cast<dds::Publisher*>(w->get_publisher())->delete_datawriter(w);
}

void ReaderDeleter::operator()(dds::DataReader* r) const noexcept {
  if (r == nullptr) return;
  r->set_listener(nullptr);
  const_cast<dds::Subscriber*>(r->get_subscriber())->delete_datareader(r);
}

ParticipantPtr makeParticipant(int domain_id, const std::string& profile) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* p =
      profile.empty() ? factory->create_participant(static_cast<dds::DomainId_t>(domain_id),
                                                    dds::PARTICIPANT_QOS_DEFAULT)
                      : factory->create_participant_with_profile(
                            static_cast<dds::DomainId_t>(domain_id), profile);
  if (p == nullptr) {
    throw DdsError("makeParticipant: Fast DDS could not create a participant on domain " +
                   std::to_string(domain_id) +
                   (profile.empty() ? std::string(" with the default QoS")
                                    : " with profile '" + profile + "'"));
  }
  return ParticipantPtr(p);
}

PublisherPtr makePublisher(dds::DomainParticipant& participant) {
  dds::Publisher* p = participant.create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  if (p == nullptr) throw DdsError("makePublisher: Fast DDS could not create a publisher");
  return PublisherPtr(p);
}

SubscriberPtr makeSubscriber(dds::DomainParticipant& participant) {
  dds::Subscriber* s = participant.create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (s == nullptr) throw DdsError("makeSubscriber: Fast DDS could not create a subscriber");
  return SubscriberPtr(s);
}

TopicPtr makeTopic(dds::DomainParticipant& participant, const std::string& name,
                   const std::string& type_name) {
  if (auto* existing = participant.lookup_topicdescription(name)) {
    if (existing->get_type_name() != type_name) {
      throw DdsError("makeTopic: topic '" + name + "' exists in this participant with type '" +
                     existing->get_type_name() + "', not '" + type_name + "'");
    }
    auto* topic = dynamic_cast<dds::Topic*>(existing);
    if (topic == nullptr) {
      throw DdsError("makeTopic: '" + name + "' is a content-filtered topic, not a topic");
    }
    return TopicPtr(topic, TopicDeleter{false});
  }
  dds::Topic* t = participant.create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) {
    throw DdsError("makeTopic: Fast DDS could not create topic '" + name + "' of type '" +
                   type_name + "'");
  }
  return TopicPtr(t, TopicDeleter{true});
}

namespace {
// Every sngnn2d type is @final and every endpoint says XCDR1 (plain CDR) explicitly
// (docs/qos.md, "Data representation"): Fast DDS 2.9's XML profiles have no element for it, so it
// is set here unless the caller chose a representation. Announced in discovery, it lets a peer
// that offers XCDR2 only see an incompatible data representation instead of matching silently.
void setXcdr1IfUnset(dds::DataRepresentationQosPolicy& policy) {
  if (policy.m_value.empty()) policy.m_value.push_back(dds::XCDR_DATA_REPRESENTATION);
}
dds::DataWriterQos withExplicitRepresentation(dds::DataWriterQos qos) {
  setXcdr1IfUnset(qos.representation());
  return qos;
}
dds::DataReaderQos withExplicitRepresentation(dds::DataReaderQos qos) {
  setXcdr1IfUnset(qos.type_consistency().representation);  // Fast DDS 2.9 keeps it there
  return qos;
}
}  // namespace

WriterPtr makeWriter(dds::Publisher& publisher, dds::Topic& topic, const dds::DataWriterQos& qos,
                     dds::DataWriterListener* listener) {
  dds::DataWriter* w =
      publisher.create_datawriter(&topic, withExplicitRepresentation(qos), listener);
  if (w == nullptr) {
    throw DdsError("makeWriter: Fast DDS could not create a writer on '" + topic.get_name() +
                   "' (inconsistent QoS?)");
  }
  return WriterPtr(w);
}

ReaderPtr makeReader(dds::Subscriber& subscriber, dds::Topic& topic, const dds::DataReaderQos& qos,
                     dds::DataReaderListener* listener) {
  dds::DataReader* r =
      subscriber.create_datareader(&topic, withExplicitRepresentation(qos), listener);
  if (r == nullptr) {
    throw DdsError("makeReader: Fast DDS could not create a reader on '" + topic.get_name() +
                   "' (inconsistent QoS?)");
  }
  return ReaderPtr(r);
}

void registerType(dds::DomainParticipant& participant, dds::TypeSupport type) {
  const std::string name = type.get_type_name();
  if (!participant.find_type(name).empty()) return;
  if (type.register_type(&participant) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("registerType: Fast DDS refused to register type '" + name + "'");
  }
}

std::string qosPolicyName(dds::QosPolicyId_t id) {
  switch (id) {
    case dds::DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case dds::DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case dds::LATENCYBUDGET_QOS_POLICY_ID:
      return "LATENCY_BUDGET";
    case dds::OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case dds::LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case dds::RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case dds::DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case dds::HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case dds::RESOURCELIMITS_QOS_POLICY_ID:
      return "RESOURCE_LIMITS";
    case dds::PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case dds::PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case dds::DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case dds::TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY_ENFORCEMENT";
    default:
      return "policy " + std::to_string(static_cast<int>(id));
  }
}

}  // namespace sngnn2d::component
