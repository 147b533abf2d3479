// Faults with real processes: a scene publisher killed and restarted, the node killed and
// restarted under a subscriber and a publisher that stay, damaged model files, and a second node
// on the same topics. Domain ids 96..99.
//
// Waits are bounded and wait for a condition (a map stamped after the fault, a Status sample
// saying so), never a fixed sleep used as synchronisation. The participants' lease is 10 s
// (sngnn2d_participant_localhost), which bounds how long a killed process stays matched.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "dds_test_util.hpp"
#include "matrix_compare.hpp"
#include "process_util.hpp"
#include "sngnn2d/socnav1.hpp"
#include "temp_dir.hpp"

namespace sngnn2d::test {
namespace {

namespace fs = std::filesystem;
using SceneWriter = TestWriter<comp::KeyedScenePubSubType>;
using StatusReader = TestReader<comp::msg::Status_PubSubType>;

constexpr int kDomainBase = 96;
constexpr const char* kLocal = "sngnn2d_participant_localhost";
// Lease of sngnn2d_participant_localhost: a killed participant is forgotten after this.
constexpr auto kLease = 10s;

std::int64_t stampNs(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 + t.nanosec();
}
std::int64_t nowNs() {
  return stampNs(comp::stampNow());
}

// The node's YAML for these tests: loopback only, no expiry surprises, fast status.
fs::path nodeYaml(const fs::path& dir) {
  const auto path = dir / "node.yaml";
  std::ofstream(path) << "qos: {participant: " << kLocal << "}\n"
                      << "scene_expiry_s: 30\nstatus_period_s: 0.2\nlog_level: info\n";
  return path;
}

std::vector<std::string> nodeArgs(const fs::path& yaml, int domain,
                                  const fs::path& model = testModelPath()) {
  return {"--model", model.string(), "--config", yaml.string(), "--domain", std::to_string(domain)};
}

// The error lines of a node's log ([error] is the component logger's prefix).
std::string errorLines(const std::string& log) {
  std::istringstream in(log);
  std::string line, errors;
  while (std::getline(in, line)) {
    if (line.find("[error]") != std::string::npos) errors += line + "\n";
  }
  return errors;
}

#ifdef SNGNN2D_SCENE_PLAYER_EXE
// A scene_player process (examples/scene_player) dies by SIGKILL while publishing and a new one
// takes its place for the same robot: the node keeps serving, forgets the dead writer after the
// lease, and reports no error.
TEST(Faults, ScenePublisherKilledAndRestarted) {
  const int domain = kDomainBase;
  const std::string d = std::to_string(domain);
  TempDir dir("faults");
  {
    std::ofstream jsonl(dir.path() / "scenes.jsonl");
    for (int i = 0; i < 3; ++i) jsonl << toSocNav1(makeScene(i)) << "\n";
  }
  Process node(nodeArgs(nodeYaml(dir.path()), domain));
  ASSERT_TRUE(node.waitForOutput("ready on domain")) << node.output();
  auto app = testParticipant(domain);
  // A listener only: scene_player is the robot's one scene writer.
  comp::CostMapClientOptions listen = clientOptions("pub");
  listen.scene_topic.clear();
  comp::CostMapClient maps(*app, listen);
  StatusReader status(*app, "sngnn2d/status", "sngnn2d_reliable");
  ASSERT_TRUE(maps.waitForNode(10s) && status.waitForMatch()) << node.output();

  const std::vector<std::string> player_args = {
      "--scenes",   (dir.path() / "scenes.jsonl").string(),
      "--domain",   d,
      "--profile",  kLocal,
      "--robot-id", "pub",
      "--count",    "100000",
      "--rate",     "20",
      "--wait",     "30"};
  auto player = std::make_unique<Process>(player_args, SNGNN2D_SCENE_PLAYER_EXE);
  ASSERT_TRUE(waitForMap(
      maps, [](const auto&) { return true; }, 30s))
      << player->output() << node.output();
  ASSERT_TRUE(status.waitFor([](const auto& s) { return s.matched_scene_writers() == 1; }, 10s));

  player->signal(SIGKILL);
  EXPECT_EQ(player->wait(), -2) << "scene_player was not killed";
  const std::int64_t killed_ns = nowNs();
  player = std::make_unique<Process>(player_args, SNGNN2D_SCENE_PLAYER_EXE);

  // Maps of the new publisher's scenes: stamped after the kill.
  const auto after = waitForMap(
      maps, [&](const auto& r) { return stampNs(r.message->header().stamp()) > killed_ns; }, 30s);
  ASSERT_TRUE(after.has_value()) << "no map for the new publisher\n"
                                 << player->output() << node.output();
  // Once the dead writer's lease has run out, the node matches exactly the new one; nothing was
  // rejected, no incompatible QoS, no error line.
  const std::int64_t lease_over_ns =
      killed_ns + std::chrono::duration_cast<std::chrono::nanoseconds>(kLease + 2s).count();
  const auto settled = status.waitFor(
      [&](const auto& s) {
        return stampNs(s.header().stamp()) > lease_over_ns && s.matched_scene_writers() == 1;
      },
      40s);
  ASSERT_TRUE(settled.has_value()) << "the node did not settle on one scene writer\n"
                                   << node.output();
  EXPECT_EQ(settled->rejected_invalid(), 0u) << settled->last_error();
  EXPECT_EQ(settled->last_error(), "");
  EXPECT_EQ(settled->incompatible_qos(), 0u);
  EXPECT_EQ(settled->dropped_expired(), 0u);
  EXPECT_GT(settled->published(), 0u);
  // And it still answers after the lease: a map newer than the settled status.
  const std::int64_t settled_ns = stampNs(settled->header().stamp());
  EXPECT_TRUE(waitForMap(
                  maps,
                  [&](const auto& r) { return stampNs(r.message->header().stamp()) > settled_ns; },
                  10s)
                  .has_value());

  player->signal(SIGTERM);
  EXPECT_EQ(player->wait(), 0) << player->output();
  node.signal(SIGTERM);
  EXPECT_EQ(node.wait(), 0) << node.output();
  EXPECT_EQ(errorLines(node.output()), "");
}
#endif

// The node dies by SIGKILL and a new one is started; the test's writer and reader (and their
// participant) stay: maps arrive again on the same reader, for the same writer's scenes, with
// the values the engine gives.
TEST(Faults, NodeKilledAndRestartedUnderTheSameEndpoints) {
  const int domain = kDomainBase + 1;
  TempDir dir("faults");
  const fs::path yaml = nodeYaml(dir.path());
  auto node = std::make_unique<Process>(nodeArgs(yaml, domain));
  ASSERT_TRUE(node->waitForOutput("ready on domain")) << node->output();
  auto app = testParticipant(domain);
  comp::CostMapClient client(*app, clientOptions("keep"));
  StatusReader status(*app, "sngnn2d/status", "sngnn2d_reliable");
  ASSERT_TRUE(client.waitForNode(10s)) << node->output();

  // 20 Hz of scenes from one writer for the whole test; every scene is kept to check its map.
  std::mutex sent_mutex;
  std::map<std::uint32_t, comp::msg::KeyedScene_> sent;
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    int k = 0;
    auto next = std::chrono::steady_clock::now();
    while (publishing) {
      // Stamped here, numbered by the client; recorded before its map can be looked up.
      auto m = sceneMsg<comp::msg::KeyedScene_>(makeScene(++k % 3), "keep", 0);
      {
        std::lock_guard lock(sent_mutex);
        try {
          const std::uint32_t seq = client.send(m);
          m.sequence_number(seq);
          sent[seq] = m;
        } catch (const comp::DdsError&) {
          // A refused write is a lost scene here, as on a busy network.
        }
      }
      next += 50ms;  // the scene rate, not a synchronisation
      std::this_thread::sleep_until(next);
    }
  });
  struct Join {
    std::atomic<bool>& flag;
    std::thread& t;
    ~Join() {
      flag = false;
      if (t.joinable()) t.join();
    }
  } join{publishing, publisher};

  ASSERT_TRUE(waitForMap(
      client, [](const auto&) { return true; }, 30s))
      << node->output();
  node->signal(SIGKILL);
  EXPECT_EQ(node->wait(), -2) << "the node was not killed";
  const std::int64_t killed_ns = nowNs();
  node = std::make_unique<Process>(nodeArgs(yaml, domain));
  ASSERT_TRUE(node->waitForOutput("ready on domain")) << node->output();

  const auto map = waitForMap(
      client, [&](const auto& r) { return stampNs(r.message->header().stamp()) > killed_ns; }, 40s);
  ASSERT_TRUE(map.has_value()) << "no map from the restarted node\n" << node->output();
  EXPECT_EQ(map->robot_id, "keep");
  comp::msg::KeyedScene_ scene;
  {
    std::lock_guard lock(sent_mutex);
    ASSERT_TRUE(sent.count(map->sequence_number));
    scene = sent.at(map->sequence_number);
  }
  EXPECT_EQ(stampNs(map->message->header().stamp()), stampNs(scene.header().stamp()));
  EXPECT_TRUE(matricesNear(map->cost, expectedCost(scene), 1e-6));
  // The status reader, too, hears the new node: counters from zero again, nothing rejected.
  const auto s = status.waitFor(
      [&](const auto& m) { return stampNs(m.header().stamp()) > killed_ns && m.published() > 0; },
      20s);
  ASSERT_TRUE(s.has_value()) << node->output();
  EXPECT_EQ(s->rejected_invalid(), 0u) << s->last_error();
  std::size_t sent_so_far = 0;
  {
    std::lock_guard lock(sent_mutex);
    sent_so_far = sent.size();
  }
  EXPECT_LT(s->received(), sent_so_far) << "the counters are not the new node's";

  publishing = false;
  publisher.join();
  node->signal(SIGTERM);
  EXPECT_EQ(node->wait(), 0) << node->output();
  EXPECT_EQ(errorLines(node->output()), "");
}

// A model file that is missing or damaged stops the node at start with exit code 3 and a message
// naming the file and the problem (Node.UnloadableModelExitsThree covers a text file).
struct DamagedModel {
  const char* name;
  // Makes the file at `path` from the shipped model's bytes (empty: no file at all).
  std::function<void(const fs::path& path, std::vector<char> bytes)> make;
  const char* problem;  // what the message must say
};

void writeBytes(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::vector<char> flipBit(std::vector<char> bytes, std::size_t at, int bit) {
  bytes.at(at) = static_cast<char>(bytes.at(at) ^ (1 << bit));
  return bytes;
}

TEST(Faults, DamagedModelFileIsNamedAndExitsThree) {
  const std::vector<DamagedModel> cases = {
      {"missing", [](const fs::path&, std::vector<char>) {}, "No such file or directory"},
      {"empty", [](const fs::path& p, std::vector<char>) { writeBytes(p, {}); }, "too short"},
      {"truncated to half",
       [](const fs::path& p, std::vector<char> b) {
         b.resize(b.size() / 2);
         writeBytes(p, b);
       },
       "truncated"},
      {"last byte missing",
       [](const fs::path& p, std::vector<char> b) {
         b.pop_back();
         writeBytes(p, b);
       },
       "truncated"},
      {"bit flipped in the weights",
       [](const fs::path& p, std::vector<char> b) { writeBytes(p, flipBit(b, b.size() / 2, 3)); },
       "checksum mismatch"},
      {"bit flipped in the header",
       [](const fs::path& p, std::vector<char> b) { writeBytes(p, flipBit(b, 40, 1)); },
       "checksum mismatch"},
      {"bit flipped in the magic",
       [](const fs::path& p, std::vector<char> b) { writeBytes(p, flipBit(b, 0, 0)); },
       "bad magic"},
      {"a directory", [](const fs::path& p, std::vector<char>) { fs::create_directory(p); },
       "is a directory, not a model file"},
      {"bit flipped in the checksum",
       [](const fs::path& p, std::vector<char> b) { writeBytes(p, flipBit(b, b.size() - 1, 7)); },
       "checksum mismatch"},
  };
  const fs::path shipped = fs::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model";
  std::vector<char> bytes;
  {
    std::ifstream in(shipped, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 1000u) << shipped;
  TempDir dir("faults");
  // The intact copy loads (the damage, not the copy, is what the node refuses).
  fs::copy_file(shipped, dir.path() / "intact.model");
  {
    Process node({"--model", (dir.path() / "intact.model").string(), "--domain",
                  std::to_string(kDomainBase + 3), "--duration", "0.1"});
    EXPECT_EQ(node.wait(), 0) << node.output();
  }
  for (std::size_t k = 0; k < cases.size(); ++k) {
    SCOPED_TRACE(cases[k].name);
    const fs::path path = dir.path() / ("damaged_" + std::to_string(k) + ".model");
    cases[k].make(path, bytes);
    Process node({"--model", path.string(), "--domain", std::to_string(kDomainBase + 2)});
    EXPECT_EQ(node.wait(), 3) << node.output();
    const std::string out = node.output();
    EXPECT_NE(out.find("cannot load model '" + path.string() + "'"), std::string::npos) << out;
    EXPECT_NE(out.find(cases[k].problem), std::string::npos) << out;
    EXPECT_EQ(out.find("ready on domain"), std::string::npos) << out;
  }
}

// A reader that keeps every sample with the writer it came from (SampleInfo::publication_handle,
// the writer's GUID, as CostMapReply::writer), with a deeper history than the profile's so that
// samples of two writers for one instance cannot replace each other before they are taken
// (keep-last is per instance, not per writer).
template <typename PubSubType>
class ByWriter : public dds::DataReaderListener {
 public:
  using Msg = typename PubSubType::type;
  struct Entry {
    Msg msg;
    std::string writer;
  };
  ByWriter(dds::DomainParticipant& p, const std::string& topic, const std::string& profile) {
    comp::registerType(p, dds::TypeSupport(new PubSubType()));
    subscriber_ = comp::makeSubscriber(p);
    topic_ = comp::makeTopic(p, topic, PubSubType().getName());
    dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
    subscriber_->get_datareader_qos_from_profile(profile, qos);
    qos.history().depth = 20;
    qos.resource_limits().max_samples_per_instance = 20;
    qos.resource_limits().max_samples = 20 * 64;
    reader_ = comp::makeReader(*subscriber_, *topic_, qos, this);
  }
  ~ByWriter() override { reader_.reset(); }
  void on_data_available(dds::DataReader* reader) override {
    Msg m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::ostringstream writer;
      writer << info.publication_handle;
      std::lock_guard lock(mutex_);
      entries_.push_back({m, writer.str()});
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  int matched() const { return matched_; }
  std::vector<Entry> entries() const {
    std::lock_guard lock(mutex_);
    return entries_;
  }
  /// The newest sample of each writer.
  std::map<std::string, Msg> lastByWriter() const {
    std::lock_guard lock(mutex_);
    std::map<std::string, Msg> last;
    for (const auto& e : entries_) last[e.writer] = e.msg;
    return last;
  }

 private:
  comp::SubscriberPtr subscriber_;
  comp::TopicPtr topic_;
  comp::ReaderPtr reader_;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  std::atomic<int> matched_{0};
};

// Two nodes with the default QoS on one domain (shared ownership): both answer every scene, so a
// subscriber gets two maps per scene with the same robot_id, sequence_number, stamp, model and
// cost values; only the writer (SampleInfo::publication_handle) and the timing tell them apart.
TEST(Faults, SecondNodeOnTheSameTopicsAlsoAnswers) {
  const int domain = kDomainBase + 2;
  TempDir dir("faults");
  const fs::path yaml = nodeYaml(dir.path());
  Process a(nodeArgs(yaml, domain));
  Process b(nodeArgs(yaml, domain));
  ASSERT_TRUE(a.waitForOutput("ready on domain") && b.waitForOutput("ready on domain"))
      << a.output() << b.output();
  auto app = testParticipant(domain);
  SceneWriter writer(*app, "sngnn2d/scene", "sngnn2d_realtime");
  // The node's own map and status profiles (history deepened, see ByWriter).
  ByWriter<comp::KeyedCostMapPubSubType> maps(*app, "sngnn2d/costmap", "sngnn2d_realtime");
  ByWriter<comp::msg::Status_PubSubType> status(*app, "sngnn2d/status", "sngnn2d_reliable");
  ASSERT_TRUE(waitUntil([&] { return writer.matched() == 2 && maps.matched() == 2; }, 30s))
      << "writer matched " << writer.matched() << ", reader matched " << maps.matched();
  // Both nodes see our writer and our reader: each one's Status says so.
  auto bothNodes = [&](const std::function<bool(const comp::msg::Status_&)>& pred) {
    const auto last = status.lastByWriter();
    return last.size() == 2 && pred(last.begin()->second) && pred(last.rbegin()->second);
  };
  ASSERT_TRUE(waitUntil(
      [&] {
        return bothNodes([](const auto& s) {
          return s.matched_scene_writers() > 0 && s.matched_map_readers() > 0;
        });
      },
      30s))
      << a.output() << b.output();

  constexpr std::uint32_t kScenes = 10;
  std::map<std::uint32_t, comp::msg::KeyedScene_> sent;
  for (std::uint32_t seq = 1; seq <= kScenes; ++seq) {
    sent[seq] = sceneMsg<comp::msg::KeyedScene_>(makeScene(static_cast<int>(seq % 3)), "dup", seq);
    ASSERT_TRUE(writer.write(sent[seq]));
    std::this_thread::sleep_for(100ms);  // a scene rate, not a synchronisation
  }
  ASSERT_TRUE(waitUntil([&] { return maps.entries().size() >= 2 * kScenes; }, 20s))
      << maps.entries().size() << " maps for " << kScenes << " scenes";

  std::map<std::uint32_t, std::vector<ByWriter<comp::KeyedCostMapPubSubType>::Entry>> by_seq;
  std::set<std::string> writers;
  for (const auto& e : maps.entries()) {
    by_seq[e.msg.sequence_number()].push_back(e);
    writers.insert(e.writer);
  }
  EXPECT_EQ(writers.size(), 2u) << "maps from " << writers.size() << " writer(s)";
  EXPECT_EQ(by_seq.size(), kScenes);
  for (const auto& [seq, answers] : by_seq) {
    SCOPED_TRACE("sequence " + std::to_string(seq));
    ASSERT_TRUE(sent.count(seq));
    ASSERT_EQ(answers.size(), 2u);
    EXPECT_NE(answers[0].writer, answers[1].writer) << "two maps from one writer";
    const MapF expected = expectedCost(sent[seq]);
    for (const auto& e : answers) {
      EXPECT_EQ(e.msg.robot_id().to_string(), "dup");
      EXPECT_EQ(stampNs(e.msg.header().stamp()), stampNs(sent[seq].header().stamp()));
      EXPECT_TRUE(matricesNear(comp::costFromMsg(e.msg), expected, 1e-6));
    }
    // Nothing in the content says which node made which.
    EXPECT_EQ(answers[0].msg.model().name(), answers[1].msg.model().name());
    EXPECT_EQ(answers[0].msg.model().version(), answers[1].msg.model().version());
    EXPECT_EQ(answers[0].msg.cost(), answers[1].msg.cost());
  }
  // Each node counted every scene and answered it; the two Status writers are told apart only by
  // their GUID (both are named after the default node_name).
  ASSERT_TRUE(waitUntil(
      [&] {
        return bothNodes([](const auto& s) {
          return s.received() == kScenes && s.published() == kScenes && s.rejected_invalid() == 0;
        });
      },
      20s));
  const auto last = status.lastByWriter();
  EXPECT_EQ(last.begin()->second.node_name(), last.rbegin()->second.node_name());
  a.signal(SIGTERM);
  b.signal(SIGTERM);
  EXPECT_EQ(a.wait(), 0) << a.output();
  EXPECT_EQ(b.wait(), 0) << b.output();
}

// Hot standby with processes: two nodes with the exclusive map profile and different strengths.
// A reader with the exclusive profile gets the strong node's maps; when the strong node is killed
// (SIGKILL: no goodbye, only its liveliness lease of 1 s runs out), the weak node's maps arrive,
// well before the participant lease (10 s) would have told.
TEST(Faults, HotStandbyTakesOverWhenTheStrongNodeIsKilled) {
  const int domain = kDomainBase + 4;
  TempDir dir("faults");
  const fs::path yaml = dir.path() / "exclusive.yaml";
  std::ofstream(yaml) << "qos: {participant: " << kLocal
                      << ", costmap_writer: sngnn2d_realtime_exclusive}\n"
                      << "scene_expiry_s: 30\nstatus_period_s: 0.2\n";
  auto withStrength = [&](int strength) {
    auto args = nodeArgs(yaml, domain);
    args.push_back("--ownership-strength");
    args.push_back(std::to_string(strength));
    return args;
  };
  Process weak(withStrength(10));
  auto strong = std::make_unique<Process>(withStrength(20));
  ASSERT_TRUE(weak.waitForOutput("ready on domain") && strong->waitForOutput("ready on domain"))
      << weak.output() << strong->output();
  auto app = testParticipant(domain);
  comp::CostMapClientOptions options = clientOptions("standby", "sngnn2d_realtime_exclusive");
  options.reply_timeout_s = 0.3;
  options.attempts = 1;
  comp::CostMapClient client(*app, options);
  ASSERT_TRUE(waitUntil(
      [&] { return client.matchedSceneReaders() == 2 && client.matchedMapWriters() == 2; }, 30s))
      << "writer matched " << client.matchedSceneReaders() << ", reader matched "
      << client.matchedMapWriters();

  // Sends one scene and waits for its map: the writer (GUID) that answered, or "" on timeout.
  auto answer = [&]() -> std::string {
    const auto map = client.request(makeScene(0));
    return map ? map->writer : std::string();
  };
  // Until the strong node has written this robot once, the first maps may be the weak one's.
  std::string owner;
  for (int k = 0; k < 20; ++k) owner = answer();
  std::set<std::string> seen_late;
  for (int k = 0; k < 10; ++k) seen_late.insert(answer());
  ASSERT_EQ(seen_late.size(), 1u) << "maps from more than one node under exclusive ownership";
  ASSERT_FALSE(owner.empty());

  strong->signal(SIGKILL);
  EXPECT_EQ(strong->wait(), -2);  // killed by the signal
  const auto killed = std::chrono::steady_clock::now();
  std::string successor;
  ASSERT_TRUE(waitUntil(
      [&] {
        successor = answer();
        return !successor.empty() && successor != owner;
      },
      8s))
      << "no map from the standby node within 8 s of the kill";
  const double takeover_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(takeover_s, 8.0);
  std::cout << "standby took over " << takeover_s << " s after the kill\n";
  weak.signal(SIGTERM);
  EXPECT_EQ(weak.wait(), 0) << weak.output();
}

}  // namespace
}  // namespace sngnn2d::test
