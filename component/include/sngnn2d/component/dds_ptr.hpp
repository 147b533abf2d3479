// RAII for Fast DDS entities: every create_* has its delete_* in a custom deleter, as ggml-cpp.h
// does for its handles. Deleting a parent deletes nothing else: declare children after their
// parent so that they are destroyed first.
//
//   ParticipantPtr participant = makeParticipant(domain_id, qos);
//   PublisherPtr publisher = makePublisher(*participant);
//   TopicPtr topic = makeTopic(*participant, "sngnn2d/costmap", type_name);
//   WriterPtr writer = makeWriter(*publisher, *topic, writer_qos, &listener);
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <memory>
#include <string>

namespace sngnn2d::component {

namespace dds = eprosima::fastdds::dds;

/// Deletes a participant after deleting whatever is still inside it.
struct ParticipantDeleter {
  void operator()(dds::DomainParticipant* p) const noexcept;
};
/// Deletes a publisher through the participant that created it.
struct PublisherDeleter {
  void operator()(dds::Publisher* p) const noexcept;
};
struct SubscriberDeleter {
  void operator()(dds::Subscriber* s) const noexcept;
};
/// `owned` is false for a topic the participant already had (found, not created by us).
struct TopicDeleter {
  bool owned = true;
  void operator()(dds::Topic* t) const noexcept;
};
/// Deletes a writer through its publisher (listener calls stop first: set_listener(nullptr)).
struct WriterDeleter {
  void operator()(dds::DataWriter* w) const noexcept;
};
struct ReaderDeleter {
  void operator()(dds::DataReader* r) const noexcept;
};

using ParticipantPtr = std::unique_ptr<dds::DomainParticipant, ParticipantDeleter>;
using PublisherPtr = std::unique_ptr<dds::Publisher, PublisherDeleter>;
using SubscriberPtr = std::unique_ptr<dds::Subscriber, SubscriberDeleter>;
using TopicPtr = std::unique_ptr<dds::Topic, TopicDeleter>;
using WriterPtr = std::unique_ptr<dds::DataWriter, WriterDeleter>;
using ReaderPtr = std::unique_ptr<dds::DataReader, ReaderDeleter>;

/// Thrown when Fast DDS refuses to create an entity; the message names the entity and the reason.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @throws DdsError naming the domain and the profile (empty profile: default QoS).
ParticipantPtr makeParticipant(int domain_id, const std::string& profile = {});
/// @throws DdsError
PublisherPtr makePublisher(dds::DomainParticipant& participant);
SubscriberPtr makeSubscriber(dds::DomainParticipant& participant);
/// The participant's topic of that name if it has one with this type (not owned: the deleter
/// leaves it), otherwise a new one. @throws DdsError naming the topic and its type.
TopicPtr makeTopic(dds::DomainParticipant& participant, const std::string& name,
                   const std::string& type_name);
/// Writers and readers are created with data representation XCDR1 when `qos` names none (Fast
/// DDS 2.9's XML cannot say it; docs/qos.md, "Data representation").
/// @throws DdsError naming the topic.
WriterPtr makeWriter(dds::Publisher& publisher, dds::Topic& topic, const dds::DataWriterQos& qos,
                     dds::DataWriterListener* listener = nullptr);
ReaderPtr makeReader(dds::Subscriber& subscriber, dds::Topic& topic, const dds::DataReaderQos& qos,
                     dds::DataReaderListener* listener = nullptr);

/// Registers `type` under its own name unless a type of that name is registered already.
/// @throws DdsError when the participant refuses it.
void registerType(dds::DomainParticipant& participant, dds::TypeSupport type);

/// Name of a QoS policy id for messages ("RELIABILITY", "DURABILITY", ...).
std::string qosPolicyName(dds::QosPolicyId_t id);

}  // namespace sngnn2d::component
