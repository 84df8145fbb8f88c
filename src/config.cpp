// Loading a case: the YAML text, the --set overrides, then one walk of the
// schema (src/config/case_schema.cpp, src/config/schema.cpp).
#include "src/config.hpp"

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "src/config/schema.hpp"

namespace sph {

CaseConfig parse_case(const std::string& text, const std::string& name_for_errors,
                      const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name_for_errors + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  if (!root || !root.IsMap()) throw ConfigError(name_for_errors + ": a case file must be a YAML mapping");
  std::set<std::string> overridden;
  for (const auto& o : overrides) schema::apply_override(root, name_for_errors, o, overridden);
  CaseConfig c;
  c.file = name_for_errors;
  schema::parse(schema::case_schema(), root, name_for_errors, overridden, c);
  return c;
}

CaseConfig load_case(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the case file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_case(ss.str(), path, overrides);
}

namespace {
std::string json_string(const std::string& s) {
  std::string r = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') r += '\\';
    if (ch == '\n') {
      r += "\\n";
      continue;
    }
    r += ch;
  }
  return r + "\"";
}
bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}
}  // namespace

std::string yaml_to_json(const YAML::Node& n, int indent) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  const std::string pad0(static_cast<std::size_t>(indent), ' ');
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "false") return s;
    if (is_number(s)) return s;
    return json_string(s);
  }
  std::string r;
  if (n.IsSequence()) {
    r = "[";
    for (std::size_t i = 0; i < n.size(); ++i) r += (i ? ", " : "") + yaml_to_json(n[i], indent + 2);
    return r + "]";
  }
  r = "{\n";
  bool first = true;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!first) r += ",\n";
    first = false;
    r += pad + json_string(it->first.Scalar()) + ": " + yaml_to_json(it->second, indent + 2);
  }
  return r + "\n" + pad0 + "}";
}

std::string case_reference_yaml() {
  // Two passes: the second shows the derived defaults the first one's case takes.
  const std::string first = schema::reference_yaml(schema::case_schema(), nullptr);
  const CaseConfig c = parse_case(first, "cases/reference.yaml", {});
  return schema::reference_yaml(schema::case_schema(), &c.resolved);
}

std::string case_keys_markdown() {
  return schema::markdown(schema::case_schema(),
                          "# Case keys\n\n"
                          "Every key of a case file, generated from `src/config/case_schema.cpp` by\n"
                          "`splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md`\n"
                          "(a test fails when this file differs from what the schema generates: edit the\n"
                          "schema, not this file). [cases/reference.yaml](../cases/reference.yaml) has the\n"
                          "same keys as a commented case that runs. Paths: `blocks.N.shape` is item N of\n"
                          "the list `blocks` (counted from 0, as `--set blocks.0.shape=circle`); list[D]\n"
                          "has D = `dimension` numbers; a unit \"times length_scale\" means the file gives\n"
                          "the value in units of `length_scale` metres. A default written as a key path\n"
                          "or a formula is derived from the keys above it.");
}

}  // namespace sph
