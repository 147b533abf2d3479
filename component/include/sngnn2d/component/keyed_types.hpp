// Type supports for the types that arrive from the wire or carry a key: register these, never the
// generated *_PubSubType of those types directly.
//
// 1. Exceptions. The generated deserialize() catches only Fast CDR's NotEnoughMemoryException:
// an encapsulation byte outside 0..3 makes read_encapsulation() throw BadParamException out of
// it, also on Fast DDS's own receive thread when it deserialises a keyed sample to compute its key
// (found by tests/fuzz/fuzz_cdr_scene). This deserialize() turns every Fast CDR exception into
// `false` (the sample is dropped), as Fast DDS expects.
//
// 2. Wire form. Our types are @final and our endpoints use XCDR1 (plain CDR, docs/qos.md). A
// payload whose encapsulation names another representation (XCDR2 from a writer whose types are
// appendable or whose data representation QoS says XCDR2; a parameter list) cannot be read:
// deserialize() counts it (WireCounters::representation_mismatch, with the last identifier seen)
// before refusing it, and counts any other payload that fails to deserialise (undecodable), so
// that neither vanishes silently. The counts are per type support, that is per participant and
// type: Component reads them from the type registered on its participant.
//
// 3. Key hash.
// fastddsgen 2.3's generated getKey() serialises the key into a member buffer that it never
// clears and copies all 16 bytes of it into the instance handle. A short robot_id therefore
// carries the tail of a longer one written before: "r1" after "robot_long1" hashes as
// 00000003 7231 006f745f6c6f6e673100 instead of 00000003 7231 0000...; one robot becomes several
// DDS instances (writer instances, which Fast DDS 2.9 never frees, run out early; keep-last
// readers hold several maps of one robot; the key no longer matches other vendors'). The shared
// buffer is also written by every thread that calls getKey at once. The RTPS specification
// (9.6.3.8) pads a key shorter than 16 bytes with zeros: this getKey serialises into a zeroed
// buffer of its own on the stack.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastrtps/utils/md5.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <string>

#include "sngnn2d_msgsPubSubTypes.h"

namespace sngnn2d::component {

/// RTPS encapsulation (representation) identifiers (DDS-XTypes 1.3, 7.6.3.1.2).
enum class WireRepresentation : std::uint16_t {
  kCdrBe = 0x0000,    ///< XCDR1 plain CDR, big endian: ours
  kCdrLe = 0x0001,    ///< XCDR1 plain CDR, little endian: ours
  kPlCdrBe = 0x0002,  ///< XCDR1 parameter list (mutable types)
  kPlCdrLe = 0x0003,
  kCdr2Be = 0x0006,  ///< XCDR2 plain (final types)
  kCdr2Le = 0x0007,
  kDCdr2Be = 0x0008,  ///< XCDR2 delimited (appendable types)
  kDCdr2Le = 0x0009,
  kPlCdr2Be = 0x000a,  ///< XCDR2 parameter list (mutable types)
  kPlCdr2Le = 0x000b,
};

/// "XCDR2 delimited, little endian (0x0009)" and the like.
inline std::string wireRepresentationName(std::uint16_t id) {
  static constexpr const char* kNames[] = {"XCDR1 plain CDR",
                                           "XCDR1 plain CDR",
                                           "XCDR1 parameter list",
                                           "XCDR1 parameter list",
                                           "XML",
                                           "XML",
                                           "XCDR2 plain",
                                           "XCDR2 plain",
                                           "XCDR2 delimited",
                                           "XCDR2 delimited",
                                           "XCDR2 parameter list",
                                           "XCDR2 parameter list"};
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%04x", static_cast<unsigned>(id));
  if (id >= std::size(kNames)) return std::string("unknown representation (") + hex + ")";
  return std::string(kNames[id]) + ((id & 1u) != 0 ? ", little endian (" : ", big endian (") + hex +
         ")";
}

/// Payloads a type support could not read, by cause. Thread-safe.
struct WireCounters {
  std::atomic<std::uint64_t> representation_mismatch{0};  ///< not XCDR1 plain CDR
  std::atomic<std::uint64_t> undecodable{0};              ///< XCDR1 but truncated or malformed
  std::atomic<std::uint16_t> last_representation{0};      ///< of the last mismatched payload

  virtual ~WireCounters() = default;
};

template <typename GeneratedPubSubType>
class WireSafeType : public GeneratedPubSubType, public WireCounters {
 public:
  using Msg = typename GeneratedPubSubType::type;

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload == nullptr || payload->length < 4 || payload->data == nullptr) {
      ++undecodable;
      return false;
    }
    const auto id = static_cast<std::uint16_t>((payload->data[0] << 8) | payload->data[1]);
    if (id != static_cast<std::uint16_t>(WireRepresentation::kCdrBe) &&
        id != static_cast<std::uint16_t>(WireRepresentation::kCdrLe)) {
      last_representation = id;
      ++representation_mismatch;
      return false;
    }
    try {
      if (GeneratedPubSubType::deserialize(payload, data)) return true;
    } catch (const eprosima::fastcdr::exception::Exception&) {
    }
    ++undecodable;
    return false;
  }

  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    if (!this->m_isGetKeyDefined) return false;
    const std::size_t max_size = Msg::getKeyMaxCdrSerializedSize();
    if (max_size > kBufferBytes) return false;  // not our types: their keys fit 16 bytes
    std::array<char, kBufferBytes> buffer{};
    eprosima::fastcdr::FastBuffer fast_buffer(buffer.data(), max_size);
    eprosima::fastcdr::Cdr ser(fast_buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
    static_cast<Msg*>(data)->serializeKey(ser);
    if (force_md5 || max_size > 16) {
      MD5 md5;  // Fast DDS declares it in the global namespace
      md5.init();
      md5.update(buffer.data(), static_cast<unsigned int>(ser.getSerializedDataLength()));
      md5.finalize();
      for (std::size_t i = 0; i < 16; ++i) handle->value[i] = md5.digest[i];
    } else {
      for (std::size_t i = 0; i < 16; ++i) {
        handle->value[i] = static_cast<eprosima::fastrtps::rtps::octet>(buffer[i]);
      }
    }
    return true;
  }

 private:
  static constexpr std::size_t kBufferBytes = 64;
};

using ScenePubSubType = WireSafeType<::sngnn2d_msgs::msg::dds_::Scene_PubSubType>;
using KeyedScenePubSubType = WireSafeType<::sngnn2d_msgs::msg::dds_::KeyedScene_PubSubType>;
using KeyedCostMapPubSubType = WireSafeType<::sngnn2d_msgs::msg::dds_::KeyedCostMap_PubSubType>;

}  // namespace sngnn2d::component
