// `sngnn2d navsim` and `sngnn2d navsim-report`: the navigation evaluation (docs/navigation.md).
//
//   sngnn2d navsim --method sngnn2d|gmm|plain --scenario A|B|C --episodes N --seed S --out DIR
//                  [--model FILE] [--via-dds [--dds-domain D]] [--jobs J] [--plots K]
//                  [--social-weight W] [--rate HZ] [--timeout S]
//     writes DIR/episodes.json (one object per episode; episode k uses seed S + k), DIR/summary.md
//     (the table) and DIR/plots/seed<S+k>.png for the first K episodes. --via-dds (sngnn2d only,
//     builds with the component: SNGNN2D_NAVSIM_DDS) takes the maps from the DDS component over
//     loopback instead of the engine in process.
//
//   sngnn2d navsim-report --out DIR [--episodes N] [--seed S] [--model FILE] [--jobs J]
//                         [--plots K] [--methods LIST] [--scenarios LIST]
//     the full protocol: every method on S_A, S_B and S_C with the same seeds; writes
//     DIR/episodes.json, DIR/report.md (tables, paired comparisons, plots) and DIR/plots/*.png.
//     sngnn2d runs only with --model or when models/sngnn2d.model exists; otherwise it is skipped
//     and the report says so.
//
// Exit status: 0 on success, 1 when a run failed, 2 for unusable input (model, options).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/sim/sim.hpp"

#ifdef SNGNN2D_NAVSIM_DDS
#include <condition_variable>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>

#include "sngnn2d/component/component.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/logger.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#endif

namespace sngnn2d::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultModel = "models/sngnn2d.model";

struct CommonArgs {
  std::uint64_t seed = 1;
  int episodes = 50;
  std::string out;
  std::string model;
  int jobs = 1;
  int plots = 3;
  double social_weight = sim::NavOptions{}.social_weight;
  double rate_hz = sim::NavOptions{}.control_rate_hz;
  double timeout_s = sim::NavOptions{}.timeout_s;
};

struct NavsimArgs : CommonArgs {
  std::string method;
  std::string scenario;
  bool via_dds = false;
  int dds_domain = 42;
};

struct ReportArgs : CommonArgs {
  std::vector<std::string> methods = {"plain", "gmm", "sngnn2d"};
  std::vector<std::string> scenarios = {"A", "B", "C"};
};

#ifdef SNGNN2D_NAVSIM_DDS
namespace comp = sngnn2d::component;
namespace dds = eprosima::fastdds::dds;

/// The sngnn2d method through the real component over loopback DDS: every cycle the simulator
/// publishes the robot-frame scene as a KeyedScene_ (robot id "navsim", a new sequence number),
/// the component (in this process, its own participant's entities) runs the engine on a worker
/// thread and answers with a KeyedCostMap_, whose cost values become the method's map. One
/// participant on 127.0.0.1 and shared memory only (sngnn2d_participant_localhost).
class DdsCostSource final : public sim::SocialCostSource,
                            public dds::DataWriterListener,
                            public dds::DataReaderListener {
 public:
  DdsCostSource(std::shared_ptr<const Engine> engine, int domain) {
    comp::loadQosFile(comp::shippedQosFile());
    participant_ = comp::makeParticipant(domain, "sngnn2d_participant_localhost");
    comp::ComponentConfig config;
    config.outputs.ros2_occupancy_grid = false;
    config.outputs.status = false;
    config.scene_expiry_s = 0.0;  // a loaded machine must not drop the simulator's scenes
    logger_ = std::make_shared<comp::Logger>(LogLevel::Warning);
    node_ = std::make_unique<comp::Component>(*participant_, config, engine, logger_);
    using ScenePS = ::sngnn2d::component::KeyedScenePubSubType;
    using MapPS = ::sngnn2d::component::KeyedCostMapPubSubType;
    comp::registerType(*participant_, dds::TypeSupport(new ScenePS()));
    comp::registerType(*participant_, dds::TypeSupport(new MapPS()));
    publisher_ = comp::makePublisher(*participant_);
    subscriber_ = comp::makeSubscriber(*participant_);
    scene_topic_ = comp::makeTopic(*participant_, config.topics.scene, ScenePS().getName());
    map_topic_ = comp::makeTopic(*participant_, config.topics.costmap, MapPS().getName());
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    publisher_->get_datawriter_qos_from_profile(config.qos.scene_reader, wq);
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    dds::DataReaderQos rq = dds::DATAREADER_QOS_DEFAULT;
    subscriber_->get_datareader_qos_from_profile(config.qos.costmap_writer, rq);
    writer_ = comp::makeWriter(*publisher_, *scene_topic_, wq, this);
    reader_ = comp::makeReader(*subscriber_, *map_topic_, rq, this);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (writer_matched_ == 0 || reader_matched_ == 0) {
      if (std::chrono::steady_clock::now() > end) {
        throw std::runtime_error(
            "--via-dds: the component's reader and writer did not match "
            "within 10 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~DdsCostSource() override {
    writer_.reset();
    reader_.reset();
    if (node_) node_->stop();
  }

  std::string name() const override { return "sngnn2d"; }

  bool socialCost(const Scene& scene, MapF& cost) const override {
    std::unique_lock lock(call_mutex_);
    ::sngnn2d_msgs::msg::dds_::KeyedScene_ m;
    comp::sceneToMsg(scene, m);
    m.header().stamp(comp::stampNow());
    m.header().frame_id("base_link");
    m.robot_id("navsim");
    // The component keeps only the newest scene per robot and its scene reader may be best
    // effort: a scene without an answer within 1 s is sent again with a new number (5 tries).
    for (int attempt = 0; attempt < 5; ++attempt) {
      const std::uint32_t seq = ++sequence_;
      m.sequence_number(seq);
      if (!writer_->write(&m)) throw std::runtime_error("--via-dds: writing the scene failed");
      std::unique_lock wait(map_mutex_);
      if (map_ready_.wait_for(wait, std::chrono::seconds(1), [&] { return answered_ == seq; })) {
        cost = comp::costFromMsg(answer_);
        return true;
      }
    }
    throw std::runtime_error("--via-dds: no cost map from the component for scene " +
                             std::to_string(sequence_) + " after 5 tries");
  }

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    writer_matched_ = s.current_count;
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    reader_matched_ = s.current_count;
  }
  void on_data_available(dds::DataReader* reader) override {
    ::sngnn2d_msgs::msg::dds_::KeyedCostMap_ m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || m.robot_id().to_string() != "navsim") continue;
      {
        std::lock_guard lock(map_mutex_);
        answer_ = m;
        answered_ = m.sequence_number();
      }
      map_ready_.notify_all();
    }
  }

 private:
  comp::ParticipantPtr participant_;
  std::shared_ptr<comp::Logger> logger_;
  std::unique_ptr<comp::Component> node_;
  comp::PublisherPtr publisher_;
  comp::SubscriberPtr subscriber_;
  comp::TopicPtr scene_topic_;
  comp::TopicPtr map_topic_;
  comp::WriterPtr writer_;
  comp::ReaderPtr reader_;
  std::atomic<int> writer_matched_{0};
  std::atomic<int> reader_matched_{0};
  mutable std::mutex call_mutex_;
  mutable std::mutex map_mutex_;
  mutable std::condition_variable map_ready_;
  mutable std::uint32_t sequence_ = 0;
  std::uint32_t answered_ = 0;
  ::sngnn2d_msgs::msg::dds_::KeyedCostMap_ answer_;
};
#endif

sim::NavOptions navOptions(const CommonArgs& a) {
  sim::NavOptions o;
  o.social_weight = a.social_weight;
  o.control_rate_hz = a.rate_hz;
  o.timeout_s = a.timeout_s;
  o.keep_trajectory = false;
  o.validate();
  return o;
}

/// Loads the engine for the sngnn2d method; nullptr with a message on failure.
std::shared_ptr<const Engine> loadEngine(const std::string& path, const char* who) {
  try {
    EngineOptions options;
    options.log = [who](LogLevel level, const std::string& message) {
      if (level >= LogLevel::Warning) std::cerr << who << ": warning: " << message << "\n";
    };
    auto engine = std::make_shared<const Engine>(loadModel(path), options);
    if (engine->header().kind != ModelKind::Map2D) {
      std::cerr << who << ": --model " << path << " is a " << toString(engine->header().kind)
                << " model; navigation needs a 2d model\n";
      return nullptr;
    }
    return engine;
  } catch (const std::exception& e) {
    std::cerr << who << ": cannot load --model " << path << ": " << e.what() << "\n";
    return nullptr;
  }
}

std::string commandLine(const std::vector<std::string>& parts) {
  std::string s = "sngnn2d";
  for (const std::string& p : parts) s += " " + p;
  return s;
}

std::string settingsText(const sim::NavOptions& o, const sim::WorldOptions& w) {
  std::ostringstream s;
  s << "Settings: robot radius " << o.sim.robot.radius_m << " m, max speed "
    << o.sim.robot.max_speed_mps << " m/s, accel " << o.sim.robot.max_accel_mps2
    << " m/s^2, max turn rate " << o.sim.robot.max_angular_speed_rps << " rad/s; simulation step "
    << o.sim.dt_s << " s; replanning at " << o.control_rate_hz << " Hz; timeout " << o.timeout_s
    << " s; goal tolerance " << o.goal_tolerance_m << " m; planner grid " << o.planner_resolution_m
    << " m, walls and objects inflated by " << o.sim.robot.radius_m + o.inflation_margin_m
    << " m; step cost length * (1 + " << o.social_weight << " * social cost); rooms "
    << w.room_side_min_m << " to " << w.room_side_max_m << " m a side, L-shaped with probability "
    << w.l_shape_probability
    << ". Metrics over the episodes that reached the goal; distances from the robot's body ("
    << o.metrics.body_offset_m << " m radius) to human centres. success = reached with no "
    << "collision.\n";
  return s.str();
}

/// Re-runs `seed` of `scenario` with trajectories kept (deterministic: the same episode).
sim::EpisodeResult rerunWithTrajectory(const std::string& scenario, std::uint64_t seed,
                                       const sim::SocialCostSource& method,
                                       const sim::NavOptions& options, sim::World& world_out) {
  sim::WorldOptions wo;
  wo.robot_planner_inflation_m = options.sim.robot.radius_m + options.inflation_margin_m;
  world_out = sim::generateWorld(seed, sim::scenarioSpec(scenario), wo);
  sim::NavOptions o = options;
  o.keep_trajectory = true;
  o.sim.world = wo;
  return sim::runEpisode(world_out, method, o);
}

void printProgress(const sim::EpisodeResult& r, int done, int total) {
  std::cerr << "  [" << r.method << " S_" << r.scenario << "] " << done << "/" << total << " seed "
            << r.seed << ": " << (r.reached ? "reached" : "timeout") << std::fixed
            << std::setprecision(1) << ", tau " << r.metrics.tau << " s, d_t " << r.metrics.d_t
            << " m, collisions " << r.collisions.total() << "\n";
}

int runNavsim(const NavsimArgs& args, const std::vector<std::string>& argv_parts) {
  const char* who = "sngnn2d navsim";
  if (args.via_dds) {
#ifndef SNGNN2D_NAVSIM_DDS
    std::cerr << who
              << ": --via-dds is not available in this build: it needs the DDS component "
                 "(target sngnn2d_component, SNGNN2D_BUILD_COMPONENT=ON with Fast DDS); run "
                 "without --via-dds to evaluate the methods in process\n";
    return 2;
#else
    if (args.method != "sngnn2d") {
      std::cerr << who << ": --via-dds runs the sngnn2d method through the component; --method "
                << args.method << " does not use it\n";
      return 2;
    }
#endif
  }
  sim::NavOptions options;
  try {
    options = navOptions(args);
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<sim::SocialCostSource> method;
  std::string model_note;
  if (args.method == "plain") {
    method = sim::makePlainMethod();
  } else if (args.method == "gmm") {
    method = sim::makeGmmMethod();
  } else {
    std::string path = args.model;
    if (path.empty()) {
      if (!fs::exists(kDefaultModel)) {
        std::cerr << who << ": --method sngnn2d needs --model FILE (no " << kDefaultModel
                  << " here)\n";
        return 2;
      }
      path = kDefaultModel;
    }
    auto engine = loadEngine(path, who);
    if (!engine) return 2;
    if (!engine->header().trained) {
      model_note = "NOTE: the model " + path +
                   " is UNTRAINED (random weights): its maps are not "
                   "human-aware, so these numbers say nothing about SNGNN-2D.";
      std::cerr << who << ": " << model_note << "\n";
    }
#ifdef SNGNN2D_NAVSIM_DDS
    if (args.via_dds) {
      try {
        method = std::make_unique<DdsCostSource>(engine, args.dds_domain);
      } catch (const std::exception& e) {
        std::cerr << who << ": --via-dds: " << e.what() << "\n";
        return 1;
      }
    }
#endif
    if (!method) method = sim::makeSngnn2dMethod(engine);
  }
  try {
    fs::create_directories(args.out);
    sim::BatchSpec spec;
    spec.scenario = args.scenario;
    spec.episodes = args.episodes;
    spec.seed = args.seed;
    spec.jobs = args.via_dds ? 1 : args.jobs;  // one scene in flight at a time over DDS
    int done = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = sim::runBatch(spec, *method, options, [&](const sim::EpisodeResult& r) {
      printProgress(r, ++done, args.episodes);
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim::writeEpisodesJson(results, fs::path(args.out) / "episodes.json");
    std::ostringstream md;
    md << "# navsim: " << args.method << " on S_" << args.scenario << "\n\n";
    md << "Command: `" << commandLine(argv_parts) << "`\n\n";
    if (args.via_dds) {
      md << "Maps from the DDS component over loopback (--via-dds, domain " << args.dds_domain
         << "): Scene out, CostMap back, every cycle.\n\n";
    }
    if (!model_note.empty()) md << "**" << model_note << "**\n\n";
    md << sim::markdownTable({sim::summarize(results)}) << "\n";
    md << settingsText(options, sim::WorldOptions{}) << "\n";
    md << "Episodes " << args.seed << " to " << args.seed + args.episodes - 1 << " (seed S + k), "
       << std::fixed << std::setprecision(1) << seconds << " s wall time with " << args.jobs
       << " job(s).\n";
    const int plots = std::min(args.plots, args.episodes);
    if (plots > 0) {
      fs::create_directories(fs::path(args.out) / "plots");
      md << "\nTrajectory plots:\n\n";
      for (int k = 0; k < plots; ++k) {
        const std::uint64_t seed = args.seed + static_cast<std::uint64_t>(k);
        sim::World world;
        const sim::EpisodeResult r =
            rerunWithTrajectory(args.scenario, seed, *method, options, world);
        const std::string name = "plots/seed" + std::to_string(seed) + ".png";
        sim::writeTrajectoryPng(world, {&r}, fs::path(args.out) / name);
        md << "![seed " << seed << "](" << name << ")\n";
      }
    }
    sim::writeTextFile(fs::path(args.out) / "summary.md", md.str());
    std::cout << md.str();
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 1;
  }
}

int runReport(const ReportArgs& args, const std::vector<std::string>& argv_parts) {
  const char* who = "sngnn2d navsim-report";
  sim::NavOptions options;
  try {
    options = navOptions(args);
    for (const std::string& s : args.scenarios) (void)sim::scenarioSpec(s);
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 2;
  }
  std::vector<std::unique_ptr<sim::SocialCostSource>> methods;
  std::vector<std::string> notes;
  for (const std::string& name : args.methods) {
    if (name == "plain") {
      methods.push_back(sim::makePlainMethod());
    } else if (name == "gmm") {
      methods.push_back(sim::makeGmmMethod());
    } else if (name == "sngnn2d") {
      std::string path = args.model;
      if (path.empty() && fs::exists(kDefaultModel)) path = kDefaultModel;
      if (path.empty()) {
        notes.push_back("sngnn2d was skipped: no --model given and no " +
                        std::string(kDefaultModel) + " in the working folder.");
        std::cerr << who << ": " << notes.back() << "\n";
        continue;
      }
      auto engine = loadEngine(path, who);
      if (!engine) return 2;
      if (!engine->header().trained) {
        notes.push_back("**The sngnn2d model " + path +
                        " is UNTRAINED (random weights): its "
                        "numbers say nothing about SNGNN-2D.**");
        std::cerr << who << ": " << notes.back() << "\n";
      }
      methods.push_back(sim::makeSngnn2dMethod(engine));
    } else {
      std::cerr << who << ": --methods: unknown method '" << name << "' (plain, gmm, sngnn2d)\n";
      return 2;
    }
  }
  try {
    fs::create_directories(fs::path(args.out) / "plots");
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<sim::EpisodeResult> all;
    std::map<std::string, std::vector<sim::EpisodeResult>> by_method;
    std::map<std::string, std::vector<sim::BatchSummary>> summaries;
    for (const auto& method : methods) {
      for (const std::string& scenario : args.scenarios) {
        sim::BatchSpec spec;
        spec.scenario = scenario;
        spec.episodes = args.episodes;
        spec.seed = args.seed;
        spec.jobs = args.jobs;
        std::cerr << who << ": " << method->name() << " on S_" << scenario << ", " << args.episodes
                  << " episodes\n";
        int done = 0;
        auto results = sim::runBatch(spec, *method, options, [&](const sim::EpisodeResult& r) {
          if (++done % 10 == 0 || done == args.episodes) printProgress(r, done, args.episodes);
        });
        summaries[method->name()].push_back(sim::summarize(results));
        for (auto& r : results) {
          by_method[method->name()].push_back(r);
          all.push_back(std::move(r));
        }
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim::writeEpisodesJson(all, fs::path(args.out) / "episodes.json");

    std::ostringstream md;
    md << "# Navigation evaluation\n\n";
    md << "Command: `" << commandLine(argv_parts) << "`\n\n";
    for (const std::string& n : notes) md << n << "\n\n";
    md << settingsText(options, sim::WorldOptions{}) << "\n";
    md << "Episodes " << args.seed << " to " << args.seed + args.episodes - 1
       << " of each scenario type, the same for every method. Wall time " << std::fixed
       << std::setprecision(0) << seconds << " s with " << args.jobs << " job(s).\n\n";
    for (const auto& method : methods) {
      md << "## " << method->name() << "\n\n"
         << sim::markdownTable(summaries[method->name()]) << "\n";
    }
    auto have = [&](const std::string& m) { return by_method.count(m) > 0; };
    const std::pair<const char*, const char*> pairs[] = {
        {"sngnn2d", "gmm"}, {"sngnn2d", "plain"}, {"gmm", "plain"}};
    bool any_pair = false;
    for (const auto& [a, b] : pairs) {
      if (!have(a) || !have(b)) continue;
      if (!any_pair) md << "## Paired comparisons\n\n";
      any_pair = true;
      md << sim::pairedComparison(by_method[a], by_method[b]) << "\n";
    }
    const int plots = std::min(args.plots, args.episodes);
    if (plots > 0 && !methods.empty()) {
      md << "## Trajectories\n\n";
      for (const std::string& scenario : args.scenarios) {
        for (int k = 0; k < plots; ++k) {
          const std::uint64_t seed = args.seed + static_cast<std::uint64_t>(k);
          sim::World world;
          std::vector<sim::EpisodeResult> runs;
          for (const auto& method : methods) {
            runs.push_back(rerunWithTrajectory(scenario, seed, *method, options, world));
          }
          std::vector<const sim::EpisodeResult*> ptrs;
          for (const auto& r : runs) ptrs.push_back(&r);
          const std::string name = "plots/S" + scenario + "_seed" + std::to_string(seed) + ".png";
          sim::writeTrajectoryPng(world, ptrs, fs::path(args.out) / name);
          md << "![S_" << scenario << " seed " << seed << "](" << name << ")\n";
        }
      }
    }
    sim::writeTextFile(fs::path(args.out) / "report.md", md.str());
    std::cout << md.str();
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return 1;
  }
}

void addCommon(CLI::App* cmd, CommonArgs& a, int default_plots) {
  a.plots = default_plots;
  cmd->add_option("--seed", a.seed, "Seed of episode 0; episode k uses seed + k")
      ->capture_default_str();
  cmd->add_option("--out", a.out, "Output folder (created if missing)")->required();
  cmd->add_option("--model", a.model,
                  std::string("SNGNN-2D model file (default ") + kDefaultModel + " if present)");
  cmd->add_option("--jobs", a.jobs, "Episodes run in parallel (results do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--plots", a.plots, "Trajectory plots to write (first episodes)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--social-weight", a.social_weight,
                  "w in the A* step cost length * (1 + w * social cost)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--rate", a.rate_hz, "Replanning rate [Hz] (at most 20)")
      ->check(CLI::Range(0.1, 20.0))
      ->capture_default_str();
  cmd->add_option("--timeout", a.timeout_s, "Episode time limit [s]")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
}

std::vector<std::string> argvParts(const CLI::App* cmd) {
  std::vector<std::string> parts{cmd->get_name()};
  for (const CLI::Option* opt : cmd->get_options()) {
    if (opt->count() == 0 || opt->get_name() == "--help") continue;
    const std::string name = opt->get_name();
    if (opt->get_type_size() == 0) {
      parts.push_back(name);
      continue;
    }
    std::string value;
    for (const std::string& r : opt->results()) value += (value.empty() ? "" : ",") + r;
    parts.push_back(name + " " + value);
  }
  return parts;
}

}  // namespace

void registerNavsim(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<NavsimArgs>();
  CLI::App* cmd = app.add_subcommand(
      "navsim", "Run navigation episodes of one method on one scenario type in the 2D simulator");
  cmd->add_option("--method", args->method,
                  "sngnn2d, gmm (Gaussian proxemics) or plain (walls only)")
      ->required()
      ->check(CLI::IsMember({"sngnn2d", "gmm", "plain"}));
  cmd->add_option("--scenario", args->scenario, "A (2 standing, 1 walking), B (4, 2) or C (5, 3)")
      ->required()
      ->check(CLI::IsMember({"A", "B", "C"}));
  cmd->add_option("--episodes", args->episodes, "Number of episodes")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  addCommon(cmd, *args, 3);
#ifdef SNGNN2D_NAVSIM_DDS
  cmd->add_flag("--via-dds", args->via_dds,
                "sngnn2d only: the maps come from the DDS component over loopback (Scene out, "
                "CostMap back) instead of the engine in process");
#else
  cmd->add_flag("--via-dds", args->via_dds,
                "Run the loop through the DDS component (not available in this build)");
#endif
  cmd->add_option("--dds-domain", args->dds_domain, "DDS domain of --via-dds")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->callback([args, cmd, &exit_code] { exit_code = runNavsim(*args, argvParts(cmd)); });
}

void registerNavsimReport(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "navsim-report",
      "Run the full protocol (every method on S_A, S_B, S_C, same seeds) and write the report");
  cmd->add_option("--episodes", args->episodes, "Episodes per scenario type and method")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  addCommon(cmd, *args, 2);
  cmd->add_option("--methods", args->methods, "Methods to run, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--scenarios", args->scenarios, "Scenario types, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->callback([args, cmd, &exit_code] { exit_code = runReport(*args, argvParts(cmd)); });
}

}  // namespace sngnn2d::cli
