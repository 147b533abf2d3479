// Loading Fast DDS XML profiles and checking that the profiles a configuration names exist.
//
// Fast DDS rejects a whole XML file when one element in it is wrong, and then loads nothing from
// it; a profile name that is not found silently falls back to nothing useful. So the node loads
// its files once at start and checks every name it will use, failing with the name, the role it
// plays and the profiles that the files do define.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sngnn2d/component/config.hpp"

namespace sngnn2d::component {

/// The profiles shipped with sngnn2d (qos/sngnn2d_qos.xml), the first of (docs/qos.md):
///  1. $SNGNN2D_QOS_FILE when set and not empty (returned as given, not checked);
///  2. for a program of the build tree this library was built in: the source tree's file;
///  3. <folder of the running program>/../share/sngnn2d/qos/sngnn2d_qos.xml, so that an installed
///     program finds the installed file wherever the prefix is (a moved copy, DESTDIR, a .deb);
///  4. <install prefix configured at build time>/share/sngnn2d/qos/sngnn2d_qos.xml.
/// @throws ConfigError naming the places looked at when none of 2-4 exists.
std::filesystem::path shippedQosFile();

/// Loads one Fast DDS XML file into the process (DomainParticipantFactory).
/// @throws ConfigError naming the file when it is missing or Fast DDS rejects it.
void loadQosFile(const std::filesystem::path& file);

/// Profile names defined in a file (a text scan of profile_name="..."), for messages.
std::vector<std::string> profileNamesInFile(const std::filesystem::path& file);

/// Kinds of profile.
enum class ProfileKind { Participant, DataWriter, DataReader };

/// Whether a profile of that kind and name is loaded.
bool profileExists(ProfileKind kind, const std::string& name);

/// Checks every non-empty profile name of `names` (the participant one only when
/// `check_participant`). @throws ConfigError listing each missing name with its role, e.g.
/// "qos: data_reader profile 'sngnn2d_realtme' (qos.scene_reader) is not loaded; loaded files
///  define: sngnn2d_realtime, ...".
void requireProfiles(const QosProfileNames& names, bool check_participant,
                     const std::vector<std::filesystem::path>& files = {});

}  // namespace sngnn2d::component
