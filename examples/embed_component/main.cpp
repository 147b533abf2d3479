// embed_component: the smallest program that runs the sngnn2d component inside a participant the
// application already has. README.md beside this file.
//
//   embed_component MODEL_FILE [DOMAIN]
//
// Exit codes (sngnn2d/base/exit_codes.hpp): 0 stopped by Ctrl-C or SIGTERM, 2 bad arguments, 3 the
// model file cannot be loaded, 4 DDS or the component failed.
#include <csignal>
#include <iostream>

#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/component/component.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/model.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: embed_component MODEL_FILE [DOMAIN]\n"
                 "exit codes: 0 stopped by a signal, 2 bad arguments, 3 model unusable, 4 DDS or "
                 "component failure\n";
    return sngnn2d::kExitUsage;
  }
  int domain = 0;
  try {
    domain = argc == 3 ? std::stoi(argv[2]) : 0;
  } catch (const std::exception&) {
    std::cerr << "embed_component: DOMAIN '" << argv[2] << "' is not a number\n";
    return sngnn2d::kExitUsage;
  }
  namespace comp = sngnn2d::component;
  // Block the stop signals before any thread exists (every thread inherits the mask), so that
  // only the sigwait below receives them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::shared_ptr<const sngnn2d::Engine> engine;
  try {
    engine = std::make_shared<const sngnn2d::Engine>(sngnn2d::loadModel(argv[1]));
  } catch (const std::exception& e) {
    std::cerr << "embed_component: cannot load model '" << argv[1] << "': " << e.what() << '\n';
    return sngnn2d::kExitModelError;
  }
  try {
    // The application's own participant (here: the shipped profiles, default transports).
    comp::loadQosFile(comp::shippedQosFile());
    comp::ParticipantPtr participant = comp::makeParticipant(domain, "sngnn2d_participant");

    // The component joins it: scenes on sngnn2d/scene in, maps on sngnn2d/costmap out.
    comp::Component component(*participant, comp::ComponentConfig{}, engine);

    // Wait for Ctrl-C; the component works on its own threads meanwhile.
    int sig = 0;
    sigwait(&set, &sig);
    const auto s = component.status();
    std::cout << "embed_component: " << s.received << " scene(s) in, " << s.published
              << " map(s) out" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "embed_component: " << e.what() << '\n';
    return sngnn2d::kExitRuntimeError;
  }
  return sngnn2d::kExitOk;
}
