// `sngnn2d navsim --via-dds`: the sngnn2d method through the real DDS component over loopback.
// The simulator links only the engine; this adapter, in the tool, puts the component between the
// two (sim must not depend on the component).
#pragma once

#include <memory>
#include <string>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/sim/navigation.hpp"

namespace sngnn2d::cli {

/// Starts the component (what sngnn2d_node runs) with `engine` on its own participant in DDS
/// domain `domain` (profile sngnn2d_participant_localhost: 127.0.0.1 and shared memory only) and a
/// component::CostMapClient for robot id "navsim" on the same participant. socialCost() sends the
/// robot-frame scene and takes the map with that sequence number (component::CostMapClient:
/// request, each unanswered scene sent again after 1 s, 5 times in all).
/// @throws DdsError (component/dds_ptr.hpp) when an entity cannot be made or the client and the
///         component do not match within 10 s; ConfigError for an unusable configuration.
std::unique_ptr<sim::SocialCostSource> makeDdsCostSource(std::shared_ptr<const Engine> engine,
                                                         int domain);

}  // namespace sngnn2d::cli
