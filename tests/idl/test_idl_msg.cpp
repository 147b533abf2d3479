// The ROS 2 .msg files (idl/ros2/sngnn2d_msgs/msg) and the IDL (idl/*/*.idl) describe the same
// types: for every X.msg, struct sngnn2d_msgs::msg::dds_::X_ has the same fields in the same order
// with the types rosidl maps them to (int32 -> int32, float64 -> double, string<=N -> string<N>,
// T[] -> sequence<T>, T[<=N] -> sequence<T, N>, T[N] -> T name[N], nested types by name), and the
// same constants (module X_Constants). The ROS 2 packages' types the IDL copies are checked
// against their upstream .msg definitions, quoted below. The package's CMakeLists.txt must list
// every .msg file (rosidl silently generates only what it lists).
//
// Both sides are turned into one form, the .msg spelling ("sngnn2d_msgs/Human[]", "string<=11"),
// and compared field by field; a mismatch names the struct, the field and both spellings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kIdlDir = fs::path(SNGNN2D_SOURCE_DIR) / "idl";
const fs::path kMsgPackage = kIdlDir / "ros2" / "sngnn2d_msgs";

struct Field {
  std::string name;
  std::string type;   // .msg spelling
  std::string value;  // constants only
};

// A type: its fields and its constants, both in declaration order.
struct Type {
  std::vector<Field> fields;
  std::vector<Field> constants;
  std::vector<std::string> annotations;  // of the struct itself ("final", "extensibility")
};

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string describe(const std::vector<Field>& fields) {
  std::string out;
  for (const auto& f : fields) {
    out += "\n    " + f.type + " " + f.name + (f.value.empty() ? "" : "=" + f.value);
  }
  return out.empty() ? "\n    (none)" : out;
}

// Field-by-field comparison; an empty result means equal.
std::string compare(const std::string& what, const std::vector<Field>& msg,
                    const std::vector<Field>& idl) {
  std::string errors;
  for (std::size_t i = 0; i < std::max(msg.size(), idl.size()); ++i) {
    if (i >= msg.size()) {
      errors +=
          "\n  " + what + " #" + std::to_string(i) + " '" + idl[i].name + "' is in the IDL only";
    } else if (i >= idl.size()) {
      errors +=
          "\n  " + what + " #" + std::to_string(i) + " '" + msg[i].name + "' is in the .msg only";
    } else if (msg[i].name != idl[i].name || msg[i].type != idl[i].type ||
               msg[i].value != idl[i].value) {
      errors += "\n  " + what + " #" + std::to_string(i) + ": .msg has '" + msg[i].type + " " +
                msg[i].name + (msg[i].value.empty() ? "" : "=" + msg[i].value) + "', IDL has '" +
                idl[i].type + " " + idl[i].name + (idl[i].value.empty() ? "" : "=" + idl[i].value) +
                "'";
    }
  }
  return errors;
}

// --- .msg ----------------------------------------------------------------------------------------

const std::map<std::string, std::string> kMsgPrimitives = {
    {"bool", "bool"},       {"byte", "byte"},     {"char", "char"},      {"float32", "float32"},
    {"float64", "float64"}, {"int8", "int8"},     {"uint8", "uint8"},    {"int16", "int16"},
    {"uint16", "uint16"},   {"int32", "int32"},   {"uint32", "uint32"},  {"int64", "int64"},
    {"uint64", "uint64"},   {"string", "string"}, {"wstring", "wstring"}};

// `type` as written in a .msg of `package`: nested types get their package ("Human" ->
// "sngnn2d_msgs/Human"), "Header" alone is std_msgs/Header (rosidl's old shorthand).
std::string msgType(const std::string& type, const std::string& package, const std::string& where) {
  static const std::regex re(R"(^([A-Za-z0-9_/]+)(<=\d+)?(\[(<=)?\d*\])?$)");
  std::smatch m;
  if (!std::regex_match(type, m, re)) throw std::runtime_error(where + ": bad type '" + type + "'");
  std::string base = m[1];
  if (!kMsgPrimitives.count(base)) {
    if (base == "Header") base = "std_msgs/Header";
    if (base.find('/') == std::string::npos) base = package + "/" + base;
  } else if (m[2].matched && base != "string" && base != "wstring") {
    throw std::runtime_error(where + ": only strings take a bound: '" + type + "'");
  }
  return base + m[2].str() + m[3].str();
}

Type parseMsg(const std::string& text, const std::string& package, const std::string& where) {
  Type t;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string type, rest;
    if (!(words >> type)) continue;
    std::getline(words, rest);
    const std::string at = where + ":" + std::to_string(n);
    if (auto eq = rest.find('='); eq != std::string::npos) {  // constant: TYPE NAME=VALUE
      auto trim = [](std::string s) {
        s.erase(0, s.find_first_not_of(" \t"));
        s.erase(s.find_last_not_of(" \t\r") + 1);
        return s;
      };
      t.constants.push_back(
          {trim(rest.substr(0, eq)), msgType(type, package, at), trim(rest.substr(eq + 1))});
      continue;
    }
    std::istringstream names(rest);
    std::string name;
    if (!(names >> name)) throw std::runtime_error(at + ": a type without a field name");
    t.fields.push_back({name, msgType(type, package, at), ""});  // a default value may follow
  }
  return t;
}

// --- IDL -----------------------------------------------------------------------------------------

struct Token {
  std::string text;
  int line;
};

std::vector<Token> tokenize(const std::string& text) {
  std::vector<Token> out;
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (text.compare(i, 2, "//") == 0 || (c == '#' && (i == 0 || text[i - 1] == '\n'))) {
      i = text.find('\n', i);  // comment or preprocessor line
      if (i == std::string::npos) break;
    } else if (text.compare(i, 2, "/*") == 0) {
      const std::size_t end = text.find("*/", i + 2);
      if (end == std::string::npos) throw std::runtime_error("unterminated /* comment");
      line += static_cast<int>(std::count(text.begin() + i, text.begin() + end, '\n'));
      i = end + 2;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '"' || c == '-' ||
               c == '.') {
      std::size_t j = i + 1;
      if (c == '"') {
        j = text.find('"', i + 1) + 1;
      } else {
        while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                   text[j] == '_' || text[j] == '.')) {
          ++j;
        }
      }
      out.push_back({text.substr(i, j - i), line});
      i = j;
    } else if (text.compare(i, 2, "::") == 0) {
      out.push_back({"::", line});
      i += 2;
    } else {
      out.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return out;
}

const std::map<std::string, std::string> kIdlPrimitives = {
    {"boolean", "bool"},   {"octet", "byte"},    {"char", "char"},     {"float", "float32"},
    {"double", "float64"}, {"int8", "int8"},     {"uint8", "uint8"},   {"int16", "int16"},
    {"short", "int16"},    {"uint16", "uint16"}, {"int32", "int32"},   {"long", "int32"},
    {"uint32", "uint32"},  {"int64", "int64"},   {"uint64", "uint64"}, {"string", "string"},
    {"wstring", "wstring"}};

class IdlParser {
 public:
  IdlParser(std::vector<Token> tokens, std::string file)
      : t_(std::move(tokens)), file_(std::move(file)) {}

  // Every struct by its full name ("sngnn2d_msgs::msg::dds_::Human_"), and every module's
  // constants by the module's full name ("sngnn2d_msgs::msg::dds_::Scene_Constants").
  void parse(std::map<std::string, Type>& types) {
    std::vector<std::string> scope;
    while (pos_ < t_.size()) definition(scope, types);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int line = pos_ < t_.size() ? t_[pos_].line : (t_.empty() ? 0 : t_.back().line);
    throw std::runtime_error(file_ + ":" + std::to_string(line) + ": " + what);
  }
  const std::string& peek(std::size_t ahead = 0) const {
    static const std::string end = "<end of file>";
    return pos_ + ahead < t_.size() ? t_[pos_ + ahead].text : end;
  }
  std::string next() {
    if (pos_ >= t_.size()) fail("unexpected end of file");
    return t_[pos_++].text;
  }
  void expect(const std::string& text) {
    if (peek() != text) fail("expected '" + text + "', found '" + peek() + "'");
    ++pos_;
  }
  // @final, @key, @extensibility(FINAL), @default(value=1): their names (arguments skipped).
  std::vector<std::string> annotations() {
    std::vector<std::string> names;
    while (peek() == "@") {
      ++pos_;
      names.push_back(next());
      if (peek() == "(") {
        int depth = 0;
        do {
          const std::string s = next();
          depth += s == "(" ? 1 : s == ")" ? -1 : 0;
        } while (depth > 0);
      }
    }
    return names;
  }
  static std::string join(const std::vector<std::string>& scope, const std::string& name) {
    std::string out;
    for (const auto& s : scope) out += s + "::";
    return out + name;
  }

  void definition(std::vector<std::string>& scope, std::map<std::string, Type>& types) {
    const std::vector<std::string> annotated = annotations();
    const std::string word = next();
    if (word == "module") {
      scope.push_back(next());
      expect("{");
      while (peek() != "}") definition(scope, types);
      expect("}");
      scope.pop_back();
    } else if (word == "struct") {
      const std::string name = join(scope, next());
      if (types.count(name) && !types[name].fields.empty()) fail("struct " + name + " twice");
      expect("{");
      Type& type = types[name];
      type.annotations = annotated;
      while (peek() != "}") {
        annotations();
        const std::string spelled = typeSpec(scope);
        std::string field = next();
        if (peek() == "[") {  // T name[N]
          ++pos_;
          const std::string n = next();
          expect("]");
          type.fields.push_back({field, spelled + "[" + n + "]", ""});
        } else {
          type.fields.push_back({field, spelled, ""});
        }
        expect(";");
      }
      expect("}");
    } else if (word == "const") {
      const std::string spelled = typeSpec(scope);
      const std::string name = next();
      expect("=");
      std::string value;
      while (peek() != ";") value += next();
      types[join(scope, "")].constants.push_back({name, spelled, value});
    } else {
      fail("unsupported IDL construct '" + word + "'");
    }
    expect(";");
  }

  // A type specification, in .msg spelling.
  std::string typeSpec(const std::vector<std::string>& scope) {
    std::string word = next();
    if (word == "unsigned") {
      word = next();
      if (word == "long" && peek() == "long") {
        ++pos_;
        return "uint64";
      }
      if (word == "long") return "uint32";
      if (word == "short") return "uint16";
      fail("unsupported type 'unsigned " + word + "'");
    }
    if (word == "long" && peek() == "long") {
      ++pos_;
      return "int64";
    }
    if (word == "sequence") {
      expect("<");
      const std::string element = typeSpec(scope);
      std::string bound;
      if (peek() == ",") {
        ++pos_;
        bound = "<=" + next();
      }
      expect(">");
      return element + "[" + bound + "]";
    }
    if (word == "string" || word == "wstring") {
      if (peek() != "<") return word;
      ++pos_;
      const std::string bound = next();
      expect(">");
      return word + "<=" + bound;
    }
    if (auto it = kIdlPrimitives.find(word); it != kIdlPrimitives.end()) return it->second;
    // A scoped name: pkg::msg::dds_::Name_ -> pkg/Name; a bare Name_ is in the current package.
    std::vector<std::string> parts = {word};
    while (peek() == "::") {
      ++pos_;
      parts.push_back(next());
    }
    if (parts.size() == 1) {
      if (scope.size() != 3) fail("unscoped type '" + word + "' outside <pkg>::msg::dds_");
      parts = {scope[0], scope[1], scope[2], word};
    }
    if (parts.size() != 4 || parts[1] != "msg" || parts[2] != "dds_" || parts[3].empty() ||
        parts[3].back() != '_') {
      fail("type '" + join({parts.begin(), parts.end() - 1}, parts.back()) +
           "' is not named <pkg>::msg::dds_::<Msg>_");
    }
    return parts[0] + "/" + parts[3].substr(0, parts[3].size() - 1);
  }

  std::vector<Token> t_;
  std::string file_;
  std::size_t pos_ = 0;
};

// Every struct of every IDL package under idl/.
const std::map<std::string, Type>& idlTypes() {
  static const std::map<std::string, Type> types = [] {
    std::map<std::string, Type> out;
    for (const char* pkg : {"builtin_interfaces", "std_msgs", "geometry_msgs", "nav_msgs",
                            "tf2_msgs", "people_msgs", "sngnn2d_msgs"}) {
      const fs::path file = kIdlDir / pkg / (std::string(pkg) + ".idl");
      IdlParser(tokenize(readText(file)), file.string()).parse(out);
    }
    return out;
  }();
  return types;
}

// The IDL struct (and constants) of ROS 2 message `pkg/Name`.
Type idlType(const std::string& pkg, const std::string& name) {
  const std::string full = pkg + "::msg::dds_::" + name + "_";
  const auto& types = idlTypes();
  auto it = types.find(full);
  if (it == types.end()) return {};
  Type t = it->second;
  if (auto c = types.find(full + "Constants::"); c != types.end())
    t.constants = c->second.constants;
  return t;
}

std::string checkMsgAgainstIdl(const std::string& pkg, const std::string& name,
                               const std::string& msg_text, const std::string& where) {
  const Type msg = parseMsg(msg_text, pkg, where);
  if (!idlTypes().count(pkg + "::msg::dds_::" + name + "_")) {
    return "\n  no struct " + pkg + "::msg::dds_::" + name + "_ in idl/" + pkg + "/" + pkg + ".idl";
  }
  const Type idl = idlType(pkg, name);
  std::string errors =
      compare("field", msg.fields, idl.fields) + compare("constant", msg.constants, idl.constants);
  if (!errors.empty()) {
    errors += "\n  .msg fields:" + describe(msg.fields) + "\n  IDL fields:" + describe(idl.fields);
  }
  return errors;
}

std::vector<fs::path> msgFiles() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kMsgPackage / "msg")) {
    if (e.path().extension() == ".msg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(IdlMsg, TheParsersSeeWhatTheFilesSay) {
  // Guards against a parser that reads nothing and so finds nothing to disagree with.
  const Type human = idlType("sngnn2d_msgs", "Human");
  ASSERT_EQ(human.fields.size(), 6u);
  EXPECT_EQ(human.fields[0].name, "id");
  EXPECT_EQ(human.fields[0].type, "int32");
  EXPECT_EQ(human.fields[5].type, "float64");
  const Type scene = idlType("sngnn2d_msgs", "Scene");
  ASSERT_GE(scene.fields.size(), 8u);
  EXPECT_EQ(scene.fields[1].type, "string<=11");
  EXPECT_EQ(scene.fields[3].type, "sngnn2d_msgs/Human[]");
  EXPECT_EQ(scene.fields[0].type, "std_msgs/Header");
  const Type parsed = parseMsg(
      "# comment\nint32 A=3\nuint8[4] bytes\nstring<=5[<=2] names \"x\"\nHeader h\n", "p", "t");
  ASSERT_EQ(parsed.constants.size(), 1u);
  EXPECT_EQ(parsed.constants[0].value, "3");
  ASSERT_EQ(parsed.fields.size(), 3u);
  EXPECT_EQ(parsed.fields[0].type, "uint8[4]");
  EXPECT_EQ(parsed.fields[1].type, "string<=5[<=2]");
  EXPECT_EQ(parsed.fields[2].type, "std_msgs/Header");
  std::map<std::string, Type> idl;
  IdlParser(tokenize("module p { module msg { module dds_ {\n"
                     "module S_Constants { const int32 A = 3; };\n"
                     "@final struct S_ { @key unsigned long long a; uint8 b[4];\n"
                     "sequence<string<5>, 2> names; std_msgs::msg::dds_::Header_ h; };\n"
                     "}; }; };"),
            "t.idl")
      .parse(idl);
  const Type& s = idl.at("p::msg::dds_::S_");
  ASSERT_EQ(s.fields.size(), 4u);
  EXPECT_EQ(s.fields[0].type, "uint64");
  EXPECT_EQ(s.fields[1].type, "uint8[4]");
  EXPECT_EQ(s.fields[2].type, "string<=5[<=2]");
  EXPECT_EQ(s.fields[3].type, "std_msgs/Header");
  EXPECT_EQ(idl.at("p::msg::dds_::S_Constants::").constants.at(0).value, "3");
}

TEST(IdlMsg, EveryMsgFileMatchesItsIdlStruct) {
  const auto files = msgFiles();
  ASSERT_GE(files.size(), 9u) << "the .msg files are gone from " << kMsgPackage;
  for (const auto& file : files) {
    const std::string name = file.stem().string();
    const std::string errors =
        checkMsgAgainstIdl("sngnn2d_msgs", name, readText(file), file.string());
    EXPECT_TRUE(errors.empty()) << file.filename().string()
                                << " vs sngnn2d_msgs::msg::dds_::" << name << "_:" << errors;
  }
}

// The wire form is explicit for every vendor's compiler (docs/qos.md, "Data representation"):
// idlc writes @final types in XCDR1, which Fast DDS 2.9 reads; an unannotated type follows the
// compiler's default extensibility, which idlc announces will become appendable (XCDR2).
TEST(IdlMsg, EveryIdlStructIsFinal) {
  const auto& types = idlTypes();
  ASSERT_GE(types.size(), 20u);
  for (const auto& [name, type] : types) {
    if (type.fields.empty()) continue;  // a module's constants
    const bool final_ = std::find(type.annotations.begin(), type.annotations.end(), "final") !=
                        type.annotations.end();
    EXPECT_TRUE(final_) << "struct " << name << " is not annotated @final";
  }
}

TEST(IdlMsg, EveryIdlStructHasAMsgFileOrIsAKeyedTwin) {
  // The keyed variants have no .msg (ROS 2 messages carry no keys) but the layout of their twin.
  const std::map<std::string, std::string> keyed = {{"KeyedScene", "Scene"},
                                                    {"KeyedCostMap", "CostMap"}};
  std::set<std::string> msgs;
  for (const auto& f : msgFiles()) msgs.insert(f.stem().string());
  const std::string prefix = "sngnn2d_msgs::msg::dds_::";
  for (const auto& [full, type] : idlTypes()) {
    if (full.rfind(prefix, 0) != 0 || full.back() != '_') continue;
    const std::string name = full.substr(prefix.size(), full.size() - prefix.size() - 1);
    if (auto twin = keyed.find(name); twin != keyed.end()) {
      EXPECT_EQ(compare("field", idlType("sngnn2d_msgs", twin->second).fields, type.fields), "")
          << full << " must have the layout of " << prefix << twin->second << "_";
    } else {
      EXPECT_TRUE(msgs.count(name)) << full << " has no " << name << ".msg in " << kMsgPackage;
    }
  }
}

TEST(IdlMsg, TheRos2PackageBuildsEveryMsgFile) {
  const std::string cmake = readText(kMsgPackage / "CMakeLists.txt");
  for (const auto& f : msgFiles()) {
    const std::string listed = "\"msg/" + f.filename().string() + "\"";
    EXPECT_NE(cmake.find(listed), std::string::npos)
        << listed << " is not in rosidl_generate_interfaces() of "
        << kMsgPackage / "CMakeLists.txt";
  }
}

TEST(IdlMsg, TheRos2TypesTheIdlCopiesMatchUpstream) {
  // ROS 2's definitions (rcl_interfaces, common_interfaces), comments dropped.
  const std::vector<std::tuple<std::string, std::string, std::string>> upstream = {
      {"builtin_interfaces", "Time", "int32 sec\nuint32 nanosec\n"},
      {"std_msgs", "Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
      {"geometry_msgs", "Point", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs", "Point32", "float32 x\nfloat32 y\nfloat32 z\n"},
      {"geometry_msgs", "Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
      {"geometry_msgs", "Pose", "Point position\nQuaternion orientation\n"},
      {"geometry_msgs", "Polygon", "Point32[] points\n"},
      {"nav_msgs", "MapMetaData",
       "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\n"
       "geometry_msgs/Pose origin\n"},
      {"nav_msgs", "OccupancyGrid", "std_msgs/Header header\nMapMetaData info\nint8[] data\n"},
      {"geometry_msgs", "Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs", "Transform", "Vector3 translation\nQuaternion rotation\n"},
      {"geometry_msgs", "TransformStamped",
       "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"},
      {"tf2_msgs", "TFMessage", "geometry_msgs/TransformStamped[] transforms\n"},
      // people_msgs (wg-perception/people, ros2 branch)
      {"people_msgs", "Person",
       "string name\ngeometry_msgs/Point position\ngeometry_msgs/Point velocity\n"
       "float64 reliability\nstring[] tagnames\nstring[] tags\n"},
      {"people_msgs", "People", "std_msgs/Header header\nPerson[] people\n"},
  };
  for (const auto& [pkg, name, text] : upstream) {
    const std::string errors = checkMsgAgainstIdl(pkg, name, text, pkg + "/" + name + ".msg");
    EXPECT_TRUE(errors.empty()) << pkg << "/msg/" << name << " (ROS 2) vs " << pkg
                                << "::msg::dds_::" << name << "_:" << errors;
  }
}

}  // namespace
