#include "dds_cost_source.hpp"

#include <chrono>

#include "sngnn2d/component/component.hpp"
#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/logger.hpp"
#include "sngnn2d/component/qos.hpp"

namespace sngnn2d::cli {
namespace {

namespace comp = sngnn2d::component;

class DdsCostSource final : public sim::SocialCostSource {
 public:
  DdsCostSource(std::shared_ptr<const Engine> engine, int domain) {
    comp::loadQosFile(comp::shippedQosFile());
    participant_ = comp::makeParticipant(domain, "sngnn2d_participant_localhost");
    comp::ComponentConfig config;
    config.outputs.ros2_occupancy_grid = false;
    config.outputs.status = false;
    config.scene_expiry_s = 0.0;  // a loaded machine must not drop the simulator's scenes
    node_ = std::make_unique<comp::Component>(*participant_, config, std::move(engine),
                                              std::make_shared<comp::Logger>(LogLevel::Warning));
    comp::CostMapClientOptions options;
    options.robot_id = "navsim";
    options.scene_topic = config.topics.scene;
    options.costmap_topic = config.topics.costmap;
    options.scene_writer_profile = config.qos.scene_reader;
    options.costmap_reader_profile = config.qos.costmap_writer;
    client_ = std::make_unique<comp::CostMapClient>(*participant_, options);
    if (!client_->waitForNode(std::chrono::seconds(10))) {
      throw comp::DdsError(
          "--via-dds: the component's reader and writer did not match within 10 s");
    }
  }
  ~DdsCostSource() override {
    client_.reset();  // no map arrives into a half-destroyed source
    node_->stop();
  }

  std::string name() const override { return "sngnn2d"; }

  bool socialCost(const Scene& scene, MapF& cost) const override {
    const std::optional<comp::CostMapReply> reply = client_->request(scene);
    if (!reply) {
      throw comp::DdsError("--via-dds: no cost map from the component after " +
                           std::to_string(client_->options().attempts) + " tries");
    }
    cost = reply->cost;
    return true;
  }

 private:
  comp::ParticipantPtr participant_;
  std::unique_ptr<comp::Component> node_;
  std::unique_ptr<comp::CostMapClient> client_;  // request() is thread-safe (serialised)
};

}  // namespace

std::unique_ptr<sim::SocialCostSource> makeDdsCostSource(std::shared_ptr<const Engine> engine,
                                                         int domain) {
  return std::make_unique<DdsCostSource>(std::move(engine), domain);
}

}  // namespace sngnn2d::cli
