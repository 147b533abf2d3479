// Type supports for the types that arrive from the wire or carry a key: register these, never the
// generated *_PubSubType of those types directly.
//
// 1. Exceptions. The generated deserialize() catches only Fast CDR's NotEnoughMemoryException:
// an encapsulation byte outside 0..3 makes read_encapsulation() throw BadParamException out of
// it, also on Fast DDS's own receive thread when it deserialises a keyed sample to compute its key
// (found by tests/fuzz/fuzz_cdr_scene). This deserialize() turns every Fast CDR exception into
// `false` (the sample is dropped), as Fast DDS expects.
//
// 2. Key hash.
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
#include <cstddef>

#include "sngnn2d_msgsPubSubTypes.h"

namespace sngnn2d::component {

template <typename GeneratedPubSubType>
class WireSafeType : public GeneratedPubSubType {
 public:
  using Msg = typename GeneratedPubSubType::type;

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return GeneratedPubSubType::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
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
