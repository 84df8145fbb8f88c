// The schema's walks: parsing a case (parse, apply_override) and writing its
// documentation (reference_yaml, markdown). See the header.
#include "src/config/schema.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace sph::schema {
namespace {

std::string join(const std::string& path, const std::string& key) {
  if (key.empty()) return path;
  return path.empty() ? key : path + "." + key;
}

struct Ctx {
  const std::string& file;
  const std::set<std::string>& overridden;  ///< key paths given by --set
};

/// One YAML mapping being read: every key read is recorded, the rest are
/// unknown keys and an error in finish(). Every value read (or defaulted) is
/// also stored in `resolved`.
class Reader {
 public:
  Reader(const Ctx& ctx, YAML::Node node, std::string path, YAML::Node resolved)
      : ctx_(ctx), node_(node), path_(std::move(path)), resolved_(resolved) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(node_, path_, "expected a mapping");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key_path, const std::string& what) const {
    std::ostringstream s;
    s << ctx_.file;
    bool from_set = false;
    for (const auto& o : ctx_.overridden)
      if (key_path == o || key_path.starts_with(o + ".")) from_set = true;
    if (from_set) {
      s << ": --set " << key_path;
    } else if (at && !at.Mark().is_null()) {
      s << ":" << at.Mark().line + 1;
    } else if (node_ && !node_.Mark().is_null()) {
      s << ":" << node_.Mark().line + 1;
    }
    s << ": key '" << key_path << "': " << what;
    throw ConfigError(s.str());
  }

  /// The value of `key`, or an undefined node (operator! true) when absent.
  /// Looked up through a const node: yaml-cpp's non-const operator[] inserts.
  YAML::Node raw(const std::string& key) {
    seen_.insert(key);
    return lookup(key);
  }
  /// The node at a dotted path below this mapping ("" = the mapping itself),
  /// without marking anything read; undefined when absent.
  YAML::Node lookup(const std::string& rel) const {
    YAML::Node n = node_;
    std::stringstream ss(rel);
    for (std::string part; std::getline(ss, part, '.');) {
      const YAML::Node& cn = n;
      if (!cn || !cn.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node next = cn[part];
      if (!next) return YAML::Node(YAML::NodeType::Undefined);
      n.reset(next);  // rebinds the handle (operator= would assign into the tree)
    }
    return n;
  }

  /// "missing (required)", naming the section's keys the schema does not
  /// know, which are often the misspelt one.
  std::string missing_message() const {
    std::string unknown;
    if (node_ && node_.IsMap())
      for (auto it = node_.begin(); it != node_.end(); ++it)
        if (!seen_.count(it->first.Scalar()) && !(known_ && known_(it->first.Scalar())))
          unknown += (unknown.empty() ? "" : ", ") + it->first.Scalar();
    return unknown.empty() ? "missing (required)" : "missing (required); unexpected key(s) here: " + unknown;
  }
  void set_known(std::function<bool(const std::string&)> known) { known_ = std::move(known); }

  Reader sub(const std::string& key) {
    YAML::Node n = raw(key);
    YAML::Node r = resolved_[key];
    if (!r || !r.IsMap()) resolved_[key] = YAML::Node(YAML::NodeType::Map);
    return Reader(ctx_, n, join(path_, key), resolved_[key]);
  }
  /// Item i of the list `key` (read with raw() before).
  Reader item(const std::string& key, const YAML::Node& n, std::size_t i, YAML::Node resolved) const {
    return Reader(ctx_, n, join(path_, key) + "." + std::to_string(i), resolved);
  }

  void set_resolved(const std::string& key, const YAML::Node& v) { resolved_[key] = v; }

  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (!seen_.count(k)) fail(it->first, join(path_, k), "unknown key");
    }
  }

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  YAML::Node resolved_;
  std::set<std::string> seen_;
  std::function<bool(const std::string&)> known_;
};

/// "x", "[x, y]": how a position of `k` components is written.
std::string position_words(std::size_t k) { return k == 1 ? "x" : k == 2 ? "[x, y]" : "[x, y, z]"; }

double number_of(Reader& r, const YAML::Node& n, const std::string& kp) {
  if (!n.IsScalar()) r.fail(n, kp, "expected a number");
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    r.fail(n, kp, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) r.fail(n, kp, "must be finite");
  return v;
}

std::vector<double> vector_of(Reader& r, const YAML::Node& n, const std::string& kp, std::size_t len) {
  if (!n.IsSequence() || n.size() != len)
    r.fail(n, kp, "expected a list of " + std::to_string(len) + " numbers");
  std::vector<double> v;
  for (std::size_t i = 0; i < len; ++i) {
    try {
      v.push_back(n[i].as<double>());
    } catch (const YAML::Exception&) {
      r.fail(n, kp, "expected a list of " + std::to_string(len) + " numbers");
    }
    if (!std::isfinite(v.back())) r.fail(n, kp, "must be finite");
  }
  return v;
}

/// A list of positions of k components (k = 1: plain numbers).
Points points_of(Reader& r, const YAML::Node& n, const std::string& kp, std::size_t k) {
  const std::string what = "expected a list of " + position_words(k) + " positions";
  if (!n.IsSequence()) r.fail(n, kp, what);
  Points v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    std::vector<double> x;
    try {
      if (k == 1) {
        x.push_back(n[i].as<double>());
      } else {
        if (!n[i].IsSequence() || n[i].size() != k) r.fail(n[i], kp, what);
        for (std::size_t a = 0; a < k; ++a) x.push_back(n[i][a].as<double>());
      }
    } catch (const YAML::Exception&) {
      r.fail(n[i], kp, what);
    }
    v.push_back(x);
  }
  return v;
}

Value value_of(const Entry& e, Reader& r, const YAML::Node& n, const std::string& kp, std::size_t dim) {
  switch (e.type) {
    case Type::Number:
      return number_of(r, n, kp);
    case Type::Integer:
      if (!n.IsScalar()) r.fail(n, kp, "expected an integer");
      try {
        return n.as<std::int64_t>();
      } catch (const YAML::Exception&) {
        r.fail(n, kp, "expected an integer, got '" + n.Scalar() + "'");
      }
    case Type::Bool:
      if (!n.IsScalar()) r.fail(n, kp, "expected true or false");
      try {
        return n.as<bool>();
      } catch (const YAML::Exception&) {
        r.fail(n, kp, "expected true or false, got '" + n.Scalar() + "'");
      }
    case Type::Choice: {
      if (!n.IsScalar()) r.fail(n, kp, "expected a string");
      std::string list;
      for (const Word& w : e.words) {
        if (w.word == n.Scalar()) return w.word;
        list += (list.empty() ? "" : " | ") + w.word;
      }
      r.fail(n, kp, "'" + n.Scalar() + "' is not one of: " + list);
    }
    case Type::String:
      if (!n.IsScalar()) r.fail(n, kp, "expected a string");
      return n.Scalar();
    case Type::Vector:
      return vector_of(r, n, kp, dim);
    default:
      return points_of(r, n, kp, dim - 1);
  }
}

/// The default of an absent key, or the "missing" error.
Value default_of(const Entry& e, Reader& r, const std::string& kp, const CaseConfig& c, const void* obj) {
  if (e.derived) return e.derived(c, obj);
  if (e.fixed) return *e.fixed;
  if (e.zero) return std::vector<double>(static_cast<std::size_t>(c.dimension), 0.0);
  if (e.type == Type::Points) return Points{};
  r.fail(r.node(), kp, r.missing_message());
}

YAML::Node node_of(const Value& v) {
  if (const auto* x = std::get_if<std::vector<double>>(&v)) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (double a : *x) out.push_back(a);
    out.SetStyle(YAML::EmitterStyle::Flow);
    return out;
  }
  if (const auto* p = std::get_if<Points>(&v)) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& x : *p) out.push_back(x.size() == 1 ? YAML::Node(x[0]) : node_of(Value(x)));
    out.SetStyle(YAML::EmitterStyle::Flow);
    return out;
  }
  return std::visit([](const auto& a) { return YAML::Node(a); }, v);
}

Value scale(Value v, double ls) {
  if (auto* x = std::get_if<double>(&v)) *x = ls * *x;
  if (auto* x = std::get_if<std::vector<double>>(&v))
    for (double& a : *x) a *= ls;
  if (auto* p = std::get_if<Points>(&v))
    for (auto& x : *p)
      for (double& a : x) a = ls * a;
  return v;
}

void report(const Reader& r, const Issue& i) {
  if (i.what.empty()) return;
  r.fail(r.lookup(i.at.empty() ? i.key : i.at), join(r.path(), i.key), i.what);
}

void read_key(const Entry& e, Reader& r, CaseConfig& c, void* obj) {
  const std::string kp = join(r.path(), e.name);
  const YAML::Node n = r.raw(e.name);
  const Value v =
      n ? value_of(e, r, n, kp, static_cast<std::size_t>(c.dimension)) : default_of(e, r, kp, c, obj);
  if (e.in_range && !e.in_range(v, c, obj)) {
    std::ostringstream s;
    if (const auto* x = std::get_if<std::int64_t>(&v))
      s << "value " << std::to_string(*x);
    else
      s << "value " << std::get<double>(v);
    s << " out of range (" << e.range_doc << ")";
    r.fail(n, kp, s.str());
  }
  r.set_resolved(e.name, node_of(v));
  const Value stored = e.scaled ? scale(v, c.length_scale) : v;
  e.store(obj, stored);
  if (e.each) {
    const Points& p = std::get<Points>(stored);
    for (std::size_t i = 0; i < p.size(); ++i)
      if (const std::string why = e.each(p[i], c); !why.empty()) r.fail(n[i], kp, why);
  }
  for (const auto& check : e.checks) report(r, check(v, c, obj));
}

void walk(const Entry& sec, Reader& r, CaseConfig& c, void* obj);

void read_list(const Entry& e, Reader& r, CaseConfig& c, void* obj) {
  const std::string kp = join(r.path(), e.name);
  const YAML::Node n = r.raw(e.name);
  if ((e.min_items > 0 && (!n || !n.IsSequence() || n.size() < e.min_items)) || (n && !n.IsSequence()))
    r.fail(n, kp, "expected " + e.expect);
  YAML::Node out(YAML::NodeType::Sequence);
  for (std::size_t i = 0; n && i < n.size(); ++i) {
    YAML::Node ri(YAML::NodeType::Map);
    Reader item = r.item(e.name, n[i], i, ri);
    walk(e, item, c, e.enter(obj));
    out.push_back(ri);
  }
  r.set_resolved(e.name, out);
}

void walk(const Entry& sec, Reader& r, CaseConfig& c, void* obj) {
  r.set_known([&sec, &c, obj](const std::string& name) {
    for (const auto& ch : sec.children)
      if (ch->type != Type::Check && ch->name == name && (!ch->applies || ch->applies(c, obj))) return true;
    return false;
  });
  for (const auto& ch : sec.children) {
    const Entry& e = *ch;
    if (e.applies && !e.applies(c, obj)) continue;
    if (e.type == Type::Section) {
      Reader sub = r.sub(e.name);
      walk(e, sub, c, e.enter ? e.enter(obj) : obj);
    } else if (e.type == Type::List) {
      read_list(e, r, c, obj);
    } else if (e.type == Type::Check) {
      report(r, e.check(c, obj));
    } else {
      read_key(e, r, c, obj);
    }
  }
  r.finish();
}

}  // namespace

void parse(const Entry& root, const YAML::Node& doc, const std::string& file,
           const std::set<std::string>& overridden, CaseConfig& c) {
  const Ctx ctx{file, overridden};
  c.resolved = YAML::Node(YAML::NodeType::Map);
  Reader top(ctx, doc, "", c.resolved);
  walk(root, top, c, &c);
}

void apply_override(YAML::Node& root, const std::string& file, const std::string& spec,
                    std::set<std::string>& overridden) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file + ": --set '" + spec + "': expected key.path=value");
  const std::string path = spec.substr(0, eq);
  const std::string value = spec.substr(eq + 1);
  YAML::Node val;
  try {
    val = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": --set " + path + ": cannot parse value '" + value + "'");
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  // Walk with a chain of nodes; yaml-cpp nodes are references into the tree.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    const std::string& p = parts[i];
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(p);
      } catch (...) {
        throw ConfigError(file + ": --set " + path + ": '" + p + "' is not a list index");
      }
      if (idx >= cur.size())
        throw ConfigError(file + ": --set " + path + ": index " + p + " past the end of the list");
      chain.push_back(cur[idx]);
    } else if (cur.IsScalar()) {
      throw ConfigError(file + ": --set " + path + ": '" + parts[i - 1 < parts.size() ? i - 1 : 0] +
                        "' is a value, not a section");
    } else {
      chain.push_back(cur[p]);
    }
  }
  YAML::Node last = chain.back();
  if (last.IsScalar())
    throw ConfigError(file + ": --set " + path + ": the parent of '" + parts.back() +
                      "' is a value, not a section");
  if (last.IsSequence()) {
    std::size_t idx = 0;
    try {
      idx = std::stoul(parts.back());
    } catch (...) {
      throw ConfigError(file + ": --set " + path + ": '" + parts.back() + "' is not a list index");
    }
    if (idx >= last.size()) throw ConfigError(file + ": --set " + path + ": index past the end of the list");
    last[idx] = val;
  } else {
    last[parts.back()] = val;
  }
  overridden.insert(path);
}

// --- the documentation ------------------------------------------------------

namespace {

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.15g", v);
  return b;
}

std::string value_text(const Value& v) {
  struct Text {
    std::string operator()(double x) const { return number_text(x); }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return x; }
    std::string operator()(const std::vector<double>& x) const {
      std::string s;
      for (double a : x) s += (s.empty() ? "" : ", ") + number_text(a);
      return "[" + s + "]";
    }
    std::string operator()(const Points& p) const {
      std::string s;
      for (const auto& x : p) s += (s.empty() ? "" : ", ") + (x.size() == 1 ? number_text(x[0]) : (*this)(x));
      return "[" + s + "]";
    }
  };
  return std::visit(Text{}, v);
}

std::string words_text(const Entry& e, const std::string& sep, const std::string& quote) {
  std::string s;
  for (const Word& w : e.words) s += (s.empty() ? "" : sep) + quote + w.word + quote;
  return s;
}

std::string type_text(const Entry& e) {
  switch (e.type) {
    case Type::Number:
      return "number";
    case Type::Integer:
      return "integer";
    case Type::Bool:
      return "bool";
    case Type::String:
      return "string";
    case Type::Choice:
      return "choice";
    case Type::Vector:
      return "list[D]";
    case Type::Points:
      return "list of positions (x in 2D, [x, y] in 3D)";
    case Type::List:
      return "list of mappings";
    default:
      return "section";
  }
}

/// The default as a phrase: "required", "0.55", "all 0", or how it is derived.
std::string default_text(const Entry& e) {
  if (e.derived) return e.derived_doc;
  if (e.fixed) return value_text(*e.fixed);
  if (e.zero) return "all 0";
  if (e.type == Type::Points) return "empty";
  if (e.type == Type::List)
    return e.min_items > 0 ? "required, at least " + std::to_string(e.min_items) : "empty";
  return "required";
}

std::string unit_text(const Entry& e) {
  if (!e.scaled) return e.unit;
  return e.unit + (e.unit.empty() ? "" : " ") + "(times length_scale)";
}

/// "type (words) unit, default ..., range, only where." of a key or list.
std::string summary(const Entry& e) {
  std::string s = type_text(e);
  if (e.type == Type::Choice) s += " (" + words_text(e, " | ", "") + ")";
  if (const std::string u = unit_text(e); !u.empty()) s += " " + u;
  const std::string d = default_text(e);
  s += d.starts_with("required") ? ", " + d : ", default " + d;
  if (!e.range_doc.empty()) s += ", " + e.range_doc;
  if (e.applies) s += ", only " + e.applies_doc;
  return s + ".";
}

/// Appends `text` as lines of at most `width` characters, the first
/// starting with `first`, the others with `rest`. Each line of the text is a
/// paragraph, wrapped; a line that starts with a space is kept as it is.
void wrap(const std::string& text, const std::string& first, const std::string& rest, std::string& out,
          std::size_t width = 79) {
  std::stringstream ss(text);
  std::string prefix = first;
  for (std::string para; std::getline(ss, para); prefix = rest) {
    if (para.empty() || para.front() == ' ') {
      std::string line = prefix + para;
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out += line + "\n";
      continue;
    }
    std::string line = prefix;
    bool empty = true;  // no word on `line` yet
    std::stringstream ws(para);
    for (std::string word; ws >> word;) {
      if (!empty && line.size() + 1 + word.size() > width) {
        out += line + "\n";
        line = rest;
        empty = true;
      }
      line += (empty ? "" : " ") + word;
      empty = false;
    }
    out += line + "\n";
  }
}

/// Writes cases/reference.yaml: comments, then `key: value` lines.
class YamlWriter {
 public:
  explicit YamlWriter(std::size_t dim) : dim_(dim) {}

  void entries(const Entry& sec, const std::string& pad, const YAML::Node& res) {
    for (const auto& ch : sec.children) {
      const Entry& e = *ch;
      if (pad.empty() && !out.empty()) out += "\n";
      if (e.type == Type::Check) {
        wrap("Check: " + e.doc, pad + "# ", pad + "#   ", out);
      } else if (e.type == Type::Section) {
        if (!e.doc.empty()) wrap(e.doc, pad + "# ", pad + "# ", out);
        out += pad + e.name + ":\n";
        const YAML::Node& cres = res;
        entries(e, pad + "  ", cres ? cres[e.name] : YAML::Node(YAML::NodeType::Undefined));
      } else if (e.type == Type::List) {
        list(e, pad);
      } else {
        key(e, pad, res);
      }
    }
  }

  std::string out;

 private:
  void key(const Entry& e, const std::string& pad, const YAML::Node& res) {
    wrap(summary(e) + (e.doc.empty() ? "" : " " + e.doc), pad + "# ", pad + "# ", out);
    for (const Word& w : e.words)
      if (!w.doc.empty()) wrap(w.word + " - " + w.doc, pad + "#   ", pad + "#     ", out);
    bool commented = static_cast<bool>(e.applies);
    std::string value;
    const YAML::Node& cres = res;
    if (e.derived) {
      commented = true;
      const YAML::Node r = cres ? cres[e.name] : YAML::Node(YAML::NodeType::Undefined);
      char* end = nullptr;
      const double x = r && r.IsScalar() ? std::strtod(r.Scalar().c_str(), &end) : 0;
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", x);
      value = end && *end == '\0' ? std::string(b) + "  # in this file" : !e.example.empty() ? e.example : "";
    } else if (!e.example.empty()) {
      value = e.example;
    } else if (e.fixed) {
      value = value_text(*e.fixed);
    } else if (e.zero) {
      value = value_text(std::vector<double>(dim_, 0.0));
    } else if (e.type == Type::Points) {
      value = "[]";
    } else {
      throw ConfigError("schema: key '" + e.name + "' is required and has no example");
    }
    out += pad + (commented ? "# " : "") + e.name + ": " + value + "\n";
  }

  void list(const Entry& e, const std::string& pad) {
    if (!e.doc.empty()) wrap(e.doc, pad + "# ", pad + "# ", out);
    wrap(summary(e) + " Keys of each item:", pad + "# ", pad + "# ", out);
    items(e, "", pad);
    if (e.example.empty()) throw ConfigError("schema: list '" + e.name + "' has no example");
    out += pad + e.name + ":\n";
    std::stringstream ss(e.example);
    for (std::string line; std::getline(ss, line);) out += pad + "  " + line + "\n";
  }

  /// The keys of a list's items, as comment lines.
  void items(const Entry& sec, const std::string& prefix, const std::string& pad) {
    for (const auto& ch : sec.children) {
      const Entry& e = *ch;
      if (e.type == Type::Check) {
        wrap("Check: " + e.doc, pad + "#   ", pad + "#     ", out);
      } else if (e.type == Type::Section || e.type == Type::List) {
        wrap(prefix + e.name + ": " + summary(e) + " " + e.doc, pad + "#   ", pad + "#     ", out);
        items(e, prefix + e.name + (e.type == Type::List ? ".N." : "."), pad);
      } else {
        wrap(prefix + e.name + ": " + summary(e) + (e.doc.empty() ? "" : " " + e.doc), pad + "#   ",
             pad + "#     ", out);
        for (const Word& w : e.words)
          if (!w.doc.empty()) wrap(w.word + " - " + w.doc, pad + "#       ", pad + "#         ", out);
      }
    }
  }

  std::size_t dim_;
};

/// Text for a Markdown table cell: '|' escaped, '<' and '>' as entities, one line.
std::string cell(const std::string& s) {
  std::string r;
  for (char ch : s) {
    if (ch == '|')
      r += "\\|";
    else if (ch == '<')
      r += "&lt;";
    else if (ch == '>')
      r += "&gt;";
    else
      r += ch == '\n' ? ' ' : ch;
  }
  return r;
}

/// Writes docs/case_keys.md: one table row per key, the checks after it.
class MarkdownWriter {
 public:
  void entries(const Entry& sec, const std::string& prefix) {
    for (const auto& ch : sec.children) {
      const Entry& e = *ch;
      const std::string path = prefix + e.name;
      if (e.type == Type::Check) {
        checks += (prefix.empty() ? std::string("- ") : "- `" + prefix.substr(0, prefix.size() - 1) + "`: ") +
                  cell(e.doc) + "\n";
        continue;
      }
      row(e, path);
      if (e.type == Type::Section) entries(e, path + ".");
      if (e.type == Type::List) entries(e, path + ".N.");
    }
  }

  std::string rows, checks;

 private:
  void row(const Entry& e, const std::string& path) {
    std::string range = e.range_doc;
    std::string doc = e.doc;
    if (e.type == Type::Choice) {
      range = words_text(e, ", ", "`");
      for (const Word& w : e.words)
        if (!w.doc.empty()) doc += " `" + w.word + "`: " + w.doc;
    }
    if (e.applies) doc += " Only " + e.applies_doc + ".";
    const bool is_key = e.type != Type::Section;
    rows += "| `" + path + "` | " + type_text(e) + " | " + cell(unit_text(e)) + " | " +
            (is_key ? cell(default_text(e)) : "") + " | " + cell(range) + " | " + cell(doc) + " |\n";
  }
};

}  // namespace

std::string reference_yaml(const Entry& root, const YAML::Node* resolved) {
  std::string head;
  wrap(root.doc, "# ", "# ", head);
  const YAML::Node none(YAML::NodeType::Undefined);
  const YAML::Node& res = resolved ? *resolved : none;
  std::size_t dim = 2;
  if (res && res["dimension"]) dim = res["dimension"].as<std::size_t>();
  YamlWriter w(dim);
  w.entries(root, "", res);
  return head + "\n" + w.out;
}

std::string markdown(const Entry& root, const std::string& intro) {
  MarkdownWriter w;
  w.entries(root, "");
  return intro +
         "\n\n| key | type | unit | default | range | what it does |\n| --- | --- | --- | --- | --- | --- "
         "|\n" +
         w.rows + "\n## Checks across keys\n\n" + w.checks;
}

}  // namespace sph::schema
