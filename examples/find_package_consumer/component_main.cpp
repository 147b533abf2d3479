// Links sngnn2d::component from the installed package: loads the shipped QoS profiles (the file the
// package config names, SNGNN2D_QOS_FILE) and checks that the component's default profiles are in
// it. No participant is created, so nothing goes on the network.
//
// Exit codes: 0 the profiles are there, 2 they are not (the message names the missing ones).
#include <cstdio>
#include <exception>
#include <filesystem>

#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/qos.hpp"

int main() {
  namespace comp = sngnn2d::component;
  const std::filesystem::path qos_file(SNGNN2D_QOS_FILE);
  try {
    comp::loadQosFile(qos_file);
    comp::requireProfiles(comp::QosProfileNames{}, true, {qos_file});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "component_consumer: %s\n", e.what());
    return 2;
  }
  std::printf("component_consumer: the default QoS profiles are in %s\n", qos_file.c_str());
  return 0;
}
