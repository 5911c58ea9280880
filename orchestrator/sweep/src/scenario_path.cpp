#include "shoal/sweep/scenario_path.hpp"

#include <cctype>

namespace shoal::sweep {
namespace {

bool IsIndex(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string Names(const YAML::Node& list) {
  std::string out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node item = list[i];
    if (item.IsMap() && item["name"] && item["name"].IsScalar()) {
      out += (out.empty() ? "" : ", ") + item["name"].Scalar();
    }
  }
  return out.empty() ? "its items have no name: use an index" : "names: " + out;
}

}  // namespace

std::vector<PathStep> ParsePath(const std::string& path) {
  std::vector<PathStep> steps;
  if (path.empty()) throw PathError("the path is empty");
  std::size_t i = 0;
  while (i < path.size()) {
    PathStep step;
    while (i < path.size() && path[i] != '.' && path[i] != '[') {
      const char c = path[i];
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
        throw PathError("character " + std::to_string(i + 1) + " ('" + std::string(1, c) +
                        "'): a key is letters, digits, '_' and '-'");
      }
      step.key += c;
      ++i;
    }
    if (step.key.empty() && (steps.empty() || i >= path.size() || path[i] != '[')) {
      throw PathError("character " + std::to_string(i + 1) + ": a key is missing");
    }
    while (i < path.size() && path[i] == '[') {
      const auto close = path.find(']', i);
      if (close == std::string::npos) throw PathError("character " + std::to_string(i + 1) + ": '[' without ']'");
      const std::string sel = path.substr(i + 1, close - i - 1);
      if (sel.empty()) throw PathError("character " + std::to_string(i + 1) + ": empty [] (give an index or a name)");
      step.selectors.push_back(sel);
      i = close + 1;
    }
    if (i < path.size()) {
      if (path[i] != '.') throw PathError("character " + std::to_string(i + 1) + ": expected '.' or '['");
      ++i;
      if (i == path.size()) throw PathError("the path ends with '.'");
    }
    steps.push_back(step);
  }
  return steps;
}

void SetByPath(YAML::Node root, const std::string& path, const YAML::Node& value) {
  const auto steps = ParsePath(path);
  // yaml-cpp's Node assignment writes through to the referenced node;
  // reset() re-binds, which is what walking down needs.
  YAML::Node cur;
  cur.reset(root);
  std::string done;  // the part of the path resolved so far, for messages
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const PathStep& st = steps[s];
    const bool last_step = s + 1 == steps.size();
    if (!st.key.empty()) {
      const std::string here = done.empty() ? st.key : done + "." + st.key;
      if (!cur.IsMap() && !cur.IsNull()) {
        throw PathError((done.empty() ? std::string("the scenario") : done) + " is not a mapping, so it has no key '" +
                        st.key + "'");
      }
      if (last_step && st.selectors.empty()) {
        cur[st.key] = YAML::Clone(value);
        return;
      }
      if (!cur[st.key] || cur[st.key].IsNull()) {
        if (!st.selectors.empty()) throw PathError(here + ": not in the scenario (a list is needed for [" + st.selectors[0] + "])");
        cur[st.key] = YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node next = cur[st.key];
      cur.reset(next);
      done = here;
    }
    for (std::size_t k = 0; k < st.selectors.size(); ++k) {
      const std::string& sel = st.selectors[k];
      const std::string here = done + "[" + sel + "]";
      if (!cur.IsSequence()) throw PathError(done + " is not a list, so [" + sel + "] selects nothing");
      YAML::Node next;
      bool found = false;
      if (IsIndex(sel)) {
        const std::size_t idx = std::stoul(sel);
        if (idx >= cur.size()) {
          throw PathError(here + ": index out of range (" + done + " has " + std::to_string(cur.size()) + " items)");
        }
        next.reset(cur[idx]);
        found = true;
      } else {
        for (std::size_t j = 0; j < cur.size(); ++j) {
          YAML::Node item = cur[j];
          if (item.IsMap() && item["name"] && item["name"].IsScalar() && item["name"].Scalar() == sel) {
            next.reset(item);
            found = true;
            break;
          }
        }
      }
      if (!found) throw PathError(here + ": no item named '" + sel + "' (" + Names(cur) + ")");
      if (last_step && k + 1 == st.selectors.size()) {
        next = YAML::Clone(value);  // writes through: the list item itself
        return;
      }
      cur.reset(next);
      done = here;
    }
  }
}

}  // namespace shoal::sweep
