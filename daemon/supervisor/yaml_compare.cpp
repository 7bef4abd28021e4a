#include "daemon/supervisor/yaml_compare.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace cellguard::supervisor {
namespace {

struct Step {
  enum class Kind { key, index, every };
  Kind kind = Kind::key;
  std::string key;
  std::size_t index = 0;
};

std::vector<Step> parse_key_path(const std::string& text) {
  std::vector<Step> steps;
  std::size_t i = 0;
  const auto bad = [&](const char* why) { throw std::invalid_argument("key path '" + text + "': " + why); };
  while (i < text.size()) {
    const std::size_t end = text.find_first_of(".[", i);
    const std::string key = text.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) bad("empty key");
    steps.push_back({Step::Kind::key, key, 0});
    i = end == std::string::npos ? text.size() : end;
    while (i < text.size() && text[i] == '[') {
      const std::size_t close = text.find(']', i);
      if (close == std::string::npos) bad("missing ']'");
      const std::string inside = text.substr(i + 1, close - i - 1);
      if (inside == "*") {
        steps.push_back({Step::Kind::every, "", 0});
      } else {
        if (inside.empty() || inside.find_first_not_of("0123456789") != std::string::npos) bad("bad index");
        steps.push_back({Step::Kind::index, "", static_cast<std::size_t>(std::stoul(inside))});
      }
      i = close + 1;
    }
    if (i < text.size()) {
      if (text[i] != '.') bad("expected '.'");
      ++i;
      if (i == text.size()) bad("ends with '.'");
    }
  }
  if (steps.empty()) bad("empty");
  return steps;
}

// Lookups that never insert into the documents.
YAML::Node child(const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || !node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& constant = node;
  YAML::Node found = constant[key];
  return found.IsDefined() ? found : YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node entry(const YAML::Node& node, std::size_t index) {
  if (!node.IsDefined() || !node.IsSequence() || index >= node.size()) {
    return YAML::Node(YAML::NodeType::Undefined);
  }
  const YAML::Node& constant = node;
  return constant[index];
}

bool present(const YAML::Node& node) { return node.IsDefined(); }

int line_of(const YAML::Node& node) {
  if (!present(node)) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

bool as_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

bool scalars_equal(const YAML::Node& a, const YAML::Node& b) {
  if (a.Scalar() == b.Scalar()) return true;
  double x = 0.0;
  double y = 0.0;
  return as_number(a.Scalar(), x) && as_number(b.Scalar(), y) && x == y;
}

std::string shown(const YAML::Node& node) {
  if (!present(node) || node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.c_str();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

class Comparison {
 public:
  explicit Comparison(std::size_t limit) : limit_(limit) {}

  // new_anchor: the nearest node of the new document that exists, for the line number.
  void walk(const YAML::Node& old_node, const YAML::Node& new_node, const YAML::Node& new_anchor,
            const std::vector<Step>& steps, std::size_t at, const std::string& path) {
    if (full()) return;
    if (at == steps.size()) {
      deep(old_node, new_node, new_anchor, path);
      return;
    }
    const Step& step = steps[at];
    switch (step.kind) {
      case Step::Kind::key: {
        const std::string next = join(path, step.key);
        descend(child(old_node, step.key), child(new_node, step.key), new_anchor, steps, at, next);
        return;
      }
      case Step::Kind::index: {
        const std::string next = indexed(path, step.index);
        descend(entry(old_node, step.index), entry(new_node, step.index), new_anchor, steps, at, next);
        return;
      }
      case Step::Kind::every: {
        if (!old_node.IsSequence() || !new_node.IsSequence()) {
          deep(old_node, new_node, new_anchor, path);
          return;
        }
        if (old_node.size() != new_node.size()) {
          add(path, new_node, sizes(old_node, new_node));
          return;
        }
        for (std::size_t i = 0; i < new_node.size(); ++i)
          walk(entry(old_node, i), entry(new_node, i), new_node, steps, at + 1, indexed(path, i));
        return;
      }
    }
  }

  void deep(const YAML::Node& a, const YAML::Node& b, const YAML::Node& anchor, const std::string& path) {
    if (full()) return;
    const YAML::Node& where = present(b) ? b : anchor;
    if (!present(a) && !present(b)) return;
    if (!present(a)) return add(path, where, "added");
    if (!present(b)) return add(path, where, "removed");
    if (a.Type() != b.Type()) return add(path, where, "changed from " + shown(a) + " to " + shown(b));
    switch (b.Type()) {
      case YAML::NodeType::Scalar:
        if (!scalars_equal(a, b)) add(path, b, "changed from " + shown(a) + " to " + shown(b));
        return;
      case YAML::NodeType::Sequence:
        if (a.size() != b.size()) return add(path, b, sizes(a, b));
        for (std::size_t i = 0; i < b.size(); ++i) deep(entry(a, i), entry(b, i), b, indexed(path, i));
        return;
      case YAML::NodeType::Map:
        for (const auto& item : b) {
          const std::string key = item.first.Scalar();
          deep(child(a, key), item.second, b, join(path, key));
        }
        for (const auto& item : a) {
          const std::string key = item.first.Scalar();
          if (!present(child(b, key))) add(join(path, key), b, "removed");
        }
        return;
      default:
        return;  // null on both sides
    }
  }

  std::vector<YamlDifference> take() { return std::move(differences_); }

 private:
  void descend(const YAML::Node& a, const YAML::Node& b, const YAML::Node& anchor,
               const std::vector<Step>& steps, std::size_t at, const std::string& path) {
    if (!present(a) && !present(b)) return;
    // One side missing: follow the other down the key path, so the difference names the selected key
    // (and a sibling of it that was added is no difference).
    walk(a, b, present(b) ? b : anchor, steps, at + 1, path);
  }

  static std::string sizes(const YAML::Node& a, const YAML::Node& b) {
    return "has " + std::to_string(b.size()) + " entries, was " + std::to_string(a.size());
  }

  void add(const std::string& path, const YAML::Node& where, std::string why) {
    if (!full())
      differences_.push_back({path.empty() ? "(top level)" : path, line_of(where), std::move(why)});
  }

  bool full() const { return differences_.size() >= limit_; }

  std::size_t limit_;
  std::vector<YamlDifference> differences_;
};

}  // namespace

std::vector<YamlDifference> compare_yaml(const YAML::Node& old_document, const YAML::Node& new_document,
                                         const std::vector<std::string>& key_paths,
                                         std::size_t max_differences) {
  Comparison comparison(max_differences);
  for (const std::string& key_path : key_paths) {
    comparison.walk(old_document, new_document, new_document, parse_key_path(key_path), 0, "");
  }
  return comparison.take();
}

std::vector<YamlDifference> compare_yaml(const YAML::Node& old_document, const YAML::Node& new_document,
                                         std::size_t max_differences) {
  Comparison comparison(max_differences);
  comparison.deep(old_document, new_document, new_document, "");
  return comparison.take();
}

std::string describe(const YamlDifference& difference, const std::string& file) {
  std::string where = file;
  if (difference.line > 0) where += ":" + std::to_string(difference.line);
  return where + ": " + difference.key + ": " + difference.why;
}

}  // namespace cellguard::supervisor
