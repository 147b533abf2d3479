#include "sngnn2d/component/qos.hpp"

#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include "sngnn2d/errors.hpp"

namespace sngnn2d::component {

namespace xml = eprosima::fastrtps::xmlparser;

namespace {

/// The running executable (/proc/self/exe), empty when the link cannot be read.
std::filesystem::path runningExecutable() {
  std::error_code ec;
  auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe;
}

/// Whether `path` is `dir` or lies below it (both made absolute and normal first).
bool isWithin(const std::filesystem::path& path, const std::filesystem::path& dir) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return false;
  const auto d = std::filesystem::weakly_canonical(dir, ec);
  if (ec) return false;
  const auto rel = p.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

bool isFile(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

}  // namespace

std::filesystem::path shippedQosFile() {
  // 1. The user's choice.
  if (const char* env = std::getenv("SNGNN2D_QOS_FILE"); env != nullptr && *env != '\0') {
    return env;
  }
  const std::filesystem::path exe = runningExecutable();
  // 2. A program of the build tree that compiled this file: the source tree's copy.
  const std::filesystem::path source(SNGNN2D_QOS_FILE);
  if (!exe.empty() && isWithin(exe, SNGNN2D_BUILD_TREE) && isFile(source)) return source;
  // 3. An installed program, wherever the prefix was moved to: <bindir>/../share/sngnn2d/qos/.
  std::vector<std::filesystem::path> tried;
  if (!exe.empty()) {
    const auto relative = (exe.parent_path() / SNGNN2D_QOS_FROM_BINDIR).lexically_normal();
    if (isFile(relative)) return relative;
    tried.push_back(relative);
  }
  // 4. Any other program linking the library: the install prefix it was configured with.
  const std::filesystem::path installed(SNGNN2D_INSTALLED_QOS_FILE);
  if (isFile(installed)) return installed;
  tried.push_back(installed);
  std::string places;
  for (const auto& p : tried) places += (places.empty() ? "'" : ", '") + p.string() + "'";
  throw ConfigError("shippedQosFile: sngnn2d_qos.xml not found (looked at " + places +
                    "); set SNGNN2D_QOS_FILE=FILE.xml or pass the file explicitly (--qos)");
}

void loadQosFile(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) {
    throw ConfigError("loadQosFile: QoS file '" + file.string() + "' not found");
  }
  const auto rc =
      eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(
          file.string());
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw ConfigError("loadQosFile: Fast DDS rejected QoS file '" + file.string() +
                      "' (one wrong element rejects the whole file and nothing in it is loaded; "
                      "Fast DDS's own error above names the element)");
  }
}

std::vector<std::string> profileNamesInFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  // A plain scan for profile_name="..." (the file may not even parse; this is for messages).
  static constexpr std::string_view kAttribute = "profile_name";
  std::set<std::string> names;
  for (auto at = s.find(kAttribute); at != std::string::npos; at = s.find(kAttribute, at + 1)) {
    auto p = s.find_first_not_of(" \t\r\n", at + kAttribute.size());
    if (p == std::string::npos || s[p] != '=') continue;
    p = s.find_first_not_of(" \t\r\n", p + 1);
    if (p == std::string::npos || (s[p] != '"' && s[p] != '\'')) continue;
    const auto end = s.find(s[p], p + 1);
    if (end == std::string::npos) break;
    names.insert(s.substr(p + 1, end - p - 1));
  }
  return {names.begin(), names.end()};
}

bool profileExists(ProfileKind kind, const std::string& name) {
  switch (kind) {
    case ProfileKind::Participant: {
      eprosima::fastrtps::ParticipantAttributes atts;
      return xml::XMLProfileManager::fillParticipantAttributes(name, atts, false) ==
             xml::XMLP_ret::XML_OK;
    }
    case ProfileKind::DataWriter: {
      eprosima::fastrtps::PublisherAttributes atts;
      return xml::XMLProfileManager::fillPublisherAttributes(name, atts, false) ==
             xml::XMLP_ret::XML_OK;
    }
    case ProfileKind::DataReader: {
      eprosima::fastrtps::SubscriberAttributes atts;
      return xml::XMLProfileManager::fillSubscriberAttributes(name, atts, false) ==
             xml::XMLP_ret::XML_OK;
    }
  }
  return false;
}

void requireProfiles(const QosProfileNames& names, bool check_participant,
                     const std::vector<std::filesystem::path>& files) {
  struct Need {
    ProfileKind kind;
    const char* kind_name;
    const char* field;
    const std::string* name;
  };
  const Need needs[] = {
      {ProfileKind::Participant, "participant", "qos.participant", &names.participant},
      {ProfileKind::DataReader, "data_reader", "qos.scene_reader", &names.scene_reader},
      {ProfileKind::DataWriter, "data_writer", "qos.costmap_writer", &names.costmap_writer},
      {ProfileKind::DataWriter, "data_writer", "qos.status_writer", &names.status_writer},
      {ProfileKind::DataReader, "data_reader", "qos.ros2_scene_reader", &names.ros2_scene_reader},
      {ProfileKind::DataWriter, "data_writer", "qos.ros2_costmap_writer",
       &names.ros2_costmap_writer},
  };
  std::string missing;
  for (const Need& n : needs) {
    if (n.name->empty()) continue;
    if (n.kind == ProfileKind::Participant && !check_participant) continue;
    if (!profileExists(n.kind, *n.name)) {
      missing += std::string(missing.empty() ? "" : "; ") + n.kind_name + " profile '" + *n.name +
                 "' (" + n.field + ") is not loaded";
    }
  }
  if (missing.empty()) return;
  std::string defined;
  for (const auto& f : files) {
    for (const auto& p : profileNamesInFile(f)) defined += (defined.empty() ? "" : ", ") + p;
  }
  throw ConfigError("requireProfiles: " + missing +
                    (files.empty() ? std::string("; no QoS file was given (--qos FILE.xml)")
                                   : "; the QoS files define: " +
                                         (defined.empty() ? std::string("nothing") : defined)));
}

}  // namespace sngnn2d::component
