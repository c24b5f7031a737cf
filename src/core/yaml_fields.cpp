#include "core/yaml_fields.hpp"
#include "core/input_text.hpp"

#include <yaml-cpp/eventhandler.h>

#include <cmath>
#include <map>
#include <sstream>
#include <utility>

#include <fmt/format.h>

namespace kinoatlas::detail {

namespace {
int line_of(const YAML::Node& node) {
  return node.IsDefined() ? node.Mark().line + 1 : 0;  // yaml-cpp counts from 0
}
}  // namespace

void YamlFields::fail(const YAML::Node& node, const std::string& field, const std::string& problem) const {
  throw InputError(file_, line_of(node), field, problem);
}

YAML::Node YamlFields::require(const YAML::Node& node, const std::string& key, const std::string& field) const {
  require_map(node, field);
  YAML::Node value = node[key];
  if (!value) fail(node, sub_field(field, key), "missing required field");
  return value;
}

void YamlFields::require_map(const YAML::Node& node, const std::string& field) const {
  if (!node.IsMap()) fail(node, field.empty() ? "(top level)" : field, "expected a mapping");
}

void YamlFields::require_sequence(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence()) fail(node, field, "expected a list");
}

void YamlFields::allow_only(const YAML::Node& map, const std::vector<std::string>& known,
                            const std::string& field) const {
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    bool ok = false;
    for (const auto& k : known) ok = ok || k == key;
    if (!ok) fail(entry.first, sub_field(field, key), "unknown field");
  }
}

double YamlFields::number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value))
    fail(node, field, fmt::format("expected a number, got '{}'", node.Scalar()));
  if (!std::isfinite(value)) fail(node, field, "must be a finite number");
  if (std::abs(value) > kMaxNumber) fail(node, field, fmt::format("must be within +-{:g} (got {})", kMaxNumber, value));
  return value;
}

double YamlFields::positive(const YAML::Node& node, const std::string& field) const {
  const double value = number(node, field);
  if (value < kMinPositive) fail(node, field, fmt::format("must be at least {:g} (got {})", kMinPositive, value));
  return value;
}

double YamlFields::non_negative(const YAML::Node& node, const std::string& field) const {
  const double value = number(node, field);
  if (value < 0.0) fail(node, field, fmt::format("must not be negative (got {})", value));
  return value;
}

std::string YamlFields::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a name");
  // Names reach pages, drawings and one-line messages: no control characters.
  if (const int c = first_control_character(node.Scalar()); c >= 0)
    fail(node, field, fmt::format("contains the control character U+{:04X}", c));
  return node.Scalar();
}

bool YamlFields::boolean(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) fail(node, field, "expected true or false");
  return value;
}

int YamlFields::integer(const YAML::Node& node, const std::string& field) const {
  long long value = 0;
  if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value)) fail(node, field, "expected a whole number");
  if (value < -2147483647LL || value > 2147483647LL) fail(node, field, "number out of range");
  return static_cast<int>(value);
}

Vec2 YamlFields::vec2(const YAML::Node& node, const std::string& field) const {
  const VecX v = vector(node, field, 2);
  return Vec2(v[0], v[1]);
}

VecX YamlFields::vector(const YAML::Node& node, const std::string& field, int expected_size) const {
  if (!node.IsSequence()) fail(node, field, "expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size)
    fail(node, field, fmt::format("expected {} numbers, got {}", expected_size, node.size()));
  VecX v(node.size());
  for (std::size_t i = 0; i < node.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = number(node[i], index_field(field, i));
  return v;
}

namespace {

// Every key of every mapping is a scalar and appears once; aliases may not
// expand the document far beyond its text (a "billion laughs" file).
class KeyCheck {
 public:
  KeyCheck(const std::string& name, std::size_t budget) : name_(name), budget_(budget) {}

  void visit(const YAML::Node& node) {
    if (++visited_ > budget_)
      throw InputError(name_, line_of(node), "(aliases)", "aliases expand the document far beyond its text");
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) visit(item);
    } else if (node.IsMap()) {
      std::map<std::string, int> lines;  // key -> line where it was first given
      for (const auto& entry : node) {
        if (!entry.first.IsScalar())
          throw InputError(name_, line_of(entry.first), "(syntax)", "a key must be a name, not a list or mapping");
        const auto [first, fresh] = lines.emplace(entry.first.Scalar(), line_of(entry.first));
        if (!fresh)
          throw InputError(name_, line_of(entry.first), first->first,
                           fmt::format("duplicate key (first given at line {})", first->second));
        visit(entry.second);
      }
    }
  }

 private:
  const std::string& name_;
  std::size_t budget_, visited_ = 0;
};

// Sees where documents start, and nothing else.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// A file holds one document. yaml-cpp 0.7's LoadAll never ends on some
// malformed text (",h$:# ": every further document starts where the first
// did), so the documents are counted here, two at most.
void require_one_document(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts documents;
  if (!parser.HandleNextDocument(documents) || !parser.HandleNextDocument(documents)) return;
  const YAML::Mark& first = documents.starts.front();
  const YAML::Mark& second = documents.starts.back();
  if (documents.starts.size() < 2 || second.pos == first.pos)
    throw InputError(name, 1, "(syntax)", "unreadable text: no end of the document can be found");
  throw InputError(name, second.line + 1, "(syntax)", "a second YAML document ('---'): a file holds one");
}

}  // namespace

YAML::Node parse_yaml_text(const std::string& text, const std::string& name) {
  require_utf8(text, name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
    require_one_document(text, name);
  } catch (const YAML::Exception& e) {
    throw InputError(name, e.mark.line + 1, "(syntax)", e.msg);
  }
  if (!root.IsMap()) throw InputError(name, 1, "(top level)", "expected a mapping of fields");
  KeyCheck(name, 16 * text.size() + 1024).visit(root);
  return root;
}

YAML::Node parse_yaml_file(const std::string& path) { return parse_yaml_text(read_input_file(path), path); }

}  // namespace kinoatlas::detail
