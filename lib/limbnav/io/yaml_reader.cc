#include "limbnav/io/yaml_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {

namespace {

std::string JoinPath(const std::string& path, const std::string& key) {
  if (key.empty()) return path;
  return path.empty() ? key : path + "." + key;
}

}  // namespace

YamlNode::YamlNode(YAML::Node node,
                   std::shared_ptr<const std::string> source,
                   std::string path)
    : node_(std::move(node)),
      source_(std::move(source)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {}

YamlNode YamlNode::Parse(const std::string& text, const std::string& source) {
  // yaml-cpp ends the document at a NUL byte without a word: whatever follows
  // it would be silently ignored (fuzz_scenario found it).
  const std::size_t nul = text.find('\0');
  LIMBNAV_REQUIRE(
      nul == std::string::npos,
      source << ":" << 1 + std::count(text.begin(), text.begin() + nul, '\n')
             << ": a NUL byte (byte " << nul << "): not a text file");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowError(source + ":" + std::to_string(e.mark.line + 1) +
               ": YAML syntax error: " + e.msg);
  }
  LIMBNAV_REQUIRE(root.IsMap(),
                  source << ": expected a YAML mapping at top level");
  return YamlNode(root, std::make_shared<const std::string>(source), "");
}

YamlNode YamlNode::LoadFile(const std::string& path) {
  return Parse(ReadFileToString(path), path);
}

std::string YamlNode::Where(const std::string& key) const {
  std::ostringstream os;
  os << *source_;
  YAML::Node child = node_.IsMap() ? node_[key] : YAML::Node();
  const YAML::Mark mark = child.IsDefined() ? child.Mark() : node_.Mark();
  if (mark.line >= 0) os << ":" << mark.line + 1;
  os << ": " << JoinPath(path_, key);
  return os.str();
}

bool YamlNode::Has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YamlNode YamlNode::Child(const std::string& key) const {
  LIMBNAV_REQUIRE(Has(key), Where(key) << ": missing");
  used_->insert(key);
  YAML::Node child = node_[key];
  LIMBNAV_REQUIRE(child.IsMap(), Where(key) << ": expected a mapping");
  return YamlNode(child, source_, JoinPath(path_, key));
}

YAML::Node YamlNode::Scalar(const std::string& key) const {
  LIMBNAV_REQUIRE(Has(key), Where(key) << ": missing");
  used_->insert(key);
  YAML::Node child = node_[key];
  LIMBNAV_REQUIRE(child.IsScalar(), Where(key) << ": expected a scalar value");
  return child;
}

double YamlNode::GetDouble(const std::string& key) const {
  const YAML::Node scalar = Scalar(key);
  double value = 0.0;
  LIMBNAV_REQUIRE(
      YAML::convert<double>::decode(scalar, value),
      Where(key) << ": expected a number, got '" << scalar.Scalar() << "'");
  LIMBNAV_REQUIRE(std::isfinite(value),
                  Where(key) << ": expected a finite number, got '"
                             << scalar.Scalar() << "'");
  return value;
}

int YamlNode::GetInt(const std::string& key) const {
  const YAML::Node scalar = Scalar(key);
  int value = 0;
  LIMBNAV_REQUIRE(
      YAML::convert<int>::decode(scalar, value),
      Where(key) << ": expected an integer, got '" << scalar.Scalar() << "'");
  return value;
}

uint64_t YamlNode::GetUint64(const std::string& key) const {
  const YAML::Node scalar = Scalar(key);
  const std::string& text = scalar.Scalar();
  // Digits only: strtoull would accept a sign and wrap a negative value.
  bool digits = !text.empty();
  for (char c : text) digits = digits && c >= '0' && c <= '9';
  errno = 0;
  const unsigned long long value =
      digits ? std::strtoull(text.c_str(), nullptr, 10) : 0ULL;
  LIMBNAV_REQUIRE(digits && errno != ERANGE,
                  Where(key) << ": expected an integer from 0 to "
                                "18446744073709551615, got '"
                             << text << "'");
  return static_cast<uint64_t>(value);
}

bool YamlNode::GetBool(const std::string& key) const {
  const YAML::Node scalar = Scalar(key);
  bool value = false;
  LIMBNAV_REQUIRE(YAML::convert<bool>::decode(scalar, value),
                  Where(key) << ": expected true or false, got '"
                             << scalar.Scalar() << "'");
  return value;
}

std::string YamlNode::GetString(const std::string& key) const {
  const std::string text = Scalar(key).Scalar();
  // The strings of these files are names and paths: a control character
  // (a tab, a line feed) is no part of either, nor is a space at either
  // end, which would not survive being written and read again as a plain
  // scalar (fuzz_scenario found one).
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    LIMBNAV_REQUIRE(c >= 0x20 && c != 0x7f,
                    Where(key) << ": control character (byte " << int{c}
                               << ") at position " << i << " of the value");
  }
  LIMBNAV_REQUIRE(text.empty() || (text.front() != ' ' && text.back() != ' '),
                  Where(key)
                      << ": a space at the start or end of '" << text << "'");
  return text;
}

std::vector<double> YamlNode::GetDoubleList(const std::string& key) const {
  LIMBNAV_REQUIRE(Has(key), Where(key) << ": missing");
  used_->insert(key);
  const YAML::Node list = node_[key];
  LIMBNAV_REQUIRE(list.IsSequence(), Where(key) << ": expected a list");
  std::vector<double> values;
  for (std::size_t i = 0; i < list.size(); ++i) {
    double value = 0.0;
    LIMBNAV_REQUIRE(list[i].IsScalar() &&
                        YAML::convert<double>::decode(list[i], value) &&
                        std::isfinite(value),
                    Where(key) << "[" << i << "]: expected a finite number");
    values.push_back(value);
  }
  return values;
}

Eigen::Quaterniond YamlNode::GetUnitQuaternion(const std::string& key) const {
  const std::vector<double> q = GetDoubleList(key);
  LIMBNAV_REQUIRE(q.size() == 4,
                  Where(key)
                      << ": expected 4 numbers [w, x, y, z], got " << q.size());
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  LIMBNAV_REQUIRE(
      std::abs(quat.norm() - 1.0) < 1e-6,
      Where(key) << ": not a unit quaternion (norm " << quat.norm() << ")");
  return std::abs(quat.norm() - 1.0) < 1e-14 ? quat : quat.normalized();
}

double YamlNode::GetDouble(const std::string& key, double fallback) const {
  return Has(key) ? GetDouble(key) : (used_->insert(key), fallback);
}
int YamlNode::GetInt(const std::string& key, int fallback) const {
  return Has(key) ? GetInt(key) : (used_->insert(key), fallback);
}
uint64_t YamlNode::GetUint64(const std::string& key, uint64_t fallback) const {
  return Has(key) ? GetUint64(key) : (used_->insert(key), fallback);
}
bool YamlNode::GetBool(const std::string& key, bool fallback) const {
  return Has(key) ? GetBool(key) : (used_->insert(key), fallback);
}
std::string YamlNode::GetString(const std::string& key,
                                const std::string& fallback) const {
  return Has(key) ? GetString(key) : (used_->insert(key), fallback);
}

double YamlNode::GetPositive(const std::string& key) const {
  const double value = GetDouble(key);
  LIMBNAV_REQUIRE(value > 0.0,
                  Where(key) << ": must be positive, got " << value);
  return value;
}

double YamlNode::GetPositive(const std::string& key, double fallback) const {
  return Has(key) ? GetPositive(key) : (used_->insert(key), fallback);
}

double YamlNode::GetNonNegative(const std::string& key, double fallback) const {
  const double value = GetDouble(key, fallback);
  LIMBNAV_REQUIRE(value >= 0.0,
                  Where(key) << ": must not be negative, got " << value);
  return value;
}

void YamlNode::RequireAllKeysUsed() const {
  if (!node_.IsMap()) return;
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    LIMBNAV_REQUIRE(used_->count(key) > 0,
                    Where(key) << ": unknown key (misspelt or unsupported)");
  }
}

}  // namespace limbnav
