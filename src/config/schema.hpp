// The machinery of the case schema; the keys themselves are declared in
// src/config/case_schema.cpp.
//
// A schema is a tree of entries: sections (YAML mappings), keys, lists of
// mappings (each item read by the list's own entries) and checks. A key is
// declared once, with its type (that of the C++ member it binds to), unit,
// default or derived default, range, enum words, whether length_scale scales
// it, and its doc text. parse() walks the tree over a YAML document and fills
// a CaseConfig and its resolved parameters; reference_yaml() and markdown()
// walk it to write cases/reference.yaml and docs/case_keys.md.
//
// Entries are read in the order they are declared: a derived default, a
// range or a check may use every key declared before it (through the
// CaseConfig being filled), and the resolved parameters keep that order.
// A key binds to a member of its section's object (the CaseConfig, a struct
// reachable from it that the section names, or a list's item), or to
// whatever an accessor `T& (Obj&)` returns.
#pragma once

#include <yaml-cpp/yaml.h>

#include <concepts>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "src/config.hpp"

namespace sph::schema {

enum class Type { Number, Integer, Bool, Choice, String, Vector, Points, Section, List, Check };

/// A list of positions with D - 1 components each (a plain number in 2D).
using Points = std::vector<std::vector<double>>;
/// A key's value in the file's units (before length_scale): Number double,
/// Integer int64, Bool, Choice the word, String, Vector D numbers, Points.
using Value = std::variant<double, std::int64_t, bool, std::string, std::vector<double>, Points>;

/// What a check found; an empty `what` is no issue.
struct Issue {
  std::string what = {};
  std::string key = {};  ///< the key path the message names, relative to the section ("" = the section)
  std::string at = {};   ///< the key whose line is given (default: `key`; absent: the section's line)
};

/// One word of a choice and the enum value it stands for.
struct Word {
  std::string word;
  std::int64_t value = 0;
  std::string doc;
};

struct Entry {
  Type type = Type::Section;
  std::string name;  ///< key name in its section ("" for the root and for checks)
  std::string doc;
  std::string unit;            ///< SI unit of the stored value, "" = none
  bool scaled = false;         ///< stored times length_scale (the resolved parameters keep the file's value)
  std::optional<Value> fixed;  ///< default, in the file's units
  bool zero = false;           ///< default all D components 0 (Vector)
  std::function<Value(const CaseConfig&, const void*)> derived;  ///< default from earlier keys
  std::string derived_doc;
  std::function<bool(const Value&, const CaseConfig&, const void*)> in_range;
  std::string range_doc;
  std::vector<Word> words;  ///< Choice
  std::function<void(void*, const Value&)> store;
  std::function<bool(const CaseConfig&, const void*)> applies;  ///< null: always
  std::string applies_doc;
  /// Run right after the key is read (the value in the file's units).
  std::vector<std::function<Issue(const Value&, const CaseConfig&, const void*)>> checks;
  /// Points: run on each position (stored units), failing at its line.
  std::function<std::string(const std::vector<double>&, const CaseConfig&)> each;
  std::string example;  ///< YAML text shown in reference.yaml (a required key, a list's items)
  // Section and List
  std::vector<std::unique_ptr<Entry>> children;
  /// Section: the object its keys bind to (null: the parent's); List: appends an item, returns it.
  std::function<void*(void*)> enter;
  std::size_t min_items = 0;  ///< List
  std::string expect;         ///< List: "a list of ..." for the type error
  // Check
  std::function<Issue(const CaseConfig&, const void*)> check;
};

namespace detail {

template <class Obj, class M>
using stored_t = std::remove_cvref_t<std::invoke_result_t<M&, Obj&>>;

/// The type a key of member type S is parsed as (a choice: its word).
template <class S>
using parsed_t = std::conditional_t<
    std::is_same_v<S, bool>, bool,
    std::conditional_t<std::is_enum_v<S>, std::string,
                       std::conditional_t<std::is_integral_v<S>, std::int64_t,
                                          std::conditional_t<std::is_floating_point_v<S>, double, S>>>>;

template <class S>
constexpr Type type_of() {
  if constexpr (std::is_same_v<S, bool>) return Type::Bool;
  if constexpr (std::is_enum_v<S>) return Type::Choice;
  if constexpr (std::is_integral_v<S> && !std::is_same_v<S, bool>) return Type::Integer;
  if constexpr (std::is_floating_point_v<S>) return Type::Number;
  if constexpr (std::is_same_v<S, std::string>) return Type::String;
  if constexpr (std::is_same_v<S, std::vector<double>>) return Type::Vector;
  if constexpr (std::is_same_v<S, Points>) return Type::Points;
}

/// f(a, b, c), f(a, b) or f(a): whichever f takes.
template <class F, class A, class B, class C>
decltype(auto) call(const F& f, const A& a, const B& b, const C& c) {
  if constexpr (std::is_invocable_v<const F&, const A&, const B&, const C&>)
    return f(a, b, c);
  else if constexpr (std::is_invocable_v<const F&, const A&, const B&>)
    return f(a, b);
  else
    return f(a);
}
template <class F, class A, class B>
decltype(auto) call(const F& f, const A& a, const B& b) {
  if constexpr (std::is_invocable_v<const F&, const A&, const B&>)
    return f(a, b);
  else
    return f(a);
}

template <class S>
Value to_value(const S& v, const Entry& e) {
  if constexpr (std::is_enum_v<S>) {
    for (const Word& w : e.words)
      if (w.value == static_cast<std::int64_t>(v)) return w.word;
    throw ConfigError("schema: key '" + e.name + "': a value without a word");
  } else if constexpr (std::is_integral_v<S> && !std::is_same_v<S, bool>) {
    return static_cast<std::int64_t>(v);
  } else {
    return Value(v);
  }
}

template <class S>
S from_value(const Value& v, const Entry& e) {
  if constexpr (std::is_enum_v<S>) {
    for (const Word& w : e.words)
      if (w.word == std::get<std::string>(v)) return static_cast<S>(w.value);
    throw ConfigError("schema: key '" + e.name + "': a word without a value");
  } else if constexpr (std::is_integral_v<S> && !std::is_same_v<S, bool>) {
    return static_cast<S>(std::get<std::int64_t>(v));
  } else {
    return std::get<parsed_t<S>>(v);
  }
}

}  // namespace detail

/// The words of a choice key of enum type E: {"word", E::Value, "doc"}.
template <class E>
struct Choice {
  const char* word;
  E value;
  const char* doc = "";
};

/// Declares one key; every setter returns the key, so a declaration is one
/// chain. Obj: the section's object; S: the member's type.
template <class Obj, class S>
class Key {
 public:
  using P = detail::parsed_t<S>;
  explicit Key(Entry& e) : e_(e) {}

  Key& doc(std::string d) {
    e_.doc = std::move(d);
    return *this;
  }
  Key& unit(std::string u) {
    e_.unit = std::move(u);
    return *this;
  }
  /// A length: stored times length_scale.
  Key& scaled() {
    e_.scaled = true;
    return *this;
  }
  /// The default, in the file's units.
  Key& def(const S& v) {
    e_.fixed = detail::to_value(v, e_);
    return *this;
  }
  /// The default of a list[D] key: all components 0.
  Key& zero() requires std::same_as<S, std::vector<double>> {
    e_.zero = true;
    return *this;
  }
  /// The default derived from keys declared before: f(c) or f(c, obj) -> S,
  /// in the file's units; `how` says how, for the documentation.
  template <class F>
  Key& derive(F f, std::string how) {
    const Entry* e = &e_;
    e_.derived = [f, e](const CaseConfig& c, const void* o) {
      return detail::to_value<S>(detail::call(f, c, *static_cast<const Obj*>(o)), *e);
    };
    e_.derived_doc = std::move(how);
    return *this;
  }
  /// ok(v), ok(v, c) or ok(v, c, obj) on the value in the file's units
  /// (defaults included); `text` names the range in the error and the docs.
  template <class F>
  Key& range(F ok, std::string text) {
    e_.in_range = [ok](const Value& v, const CaseConfig& c, const void* o) {
      return detail::call(ok, std::get<P>(v), c, *static_cast<const Obj*>(o));
    };
    e_.range_doc = std::move(text);
    return *this;
  }
  /// The key exists only where f(c) or f(c, obj) holds (elsewhere it is an
  /// unknown key); `doc` says where, for the documentation.
  template <class F>
  Key& when(F f, std::string doc) {
    e_.applies = [f](const CaseConfig& c, const void* o) {
      return detail::call(f, c, *static_cast<const Obj*>(o));
    };
    e_.applies_doc = std::move(doc);
    return *this;
  }
  /// f(v[, c[, obj]]) -> the reason the value is refused, "" when it is fine;
  /// run right after the key is stored, the error names this key.
  template <class F>
  Key& check(F f) {
    const std::string name = e_.name;
    e_.checks.push_back([f, name](const Value& v, const CaseConfig& c, const void* o) {
      return Issue{detail::call(f, std::get<P>(v), c, *static_cast<const Obj*>(o)), name, name};
    });
    return *this;
  }
  /// Points: f(position [m], c) -> the reason a position is refused, "" when fine.
  template <class F>
  Key& each(F f) requires std::same_as<S, Points> {
    e_.each = f;
    return *this;
  }
  /// The value shown in cases/reference.yaml (YAML text); a required key needs one.
  Key& example(std::string yaml) {
    e_.example = std::move(yaml);
    return *this;
  }

 private:
  Entry& e_;
};

/// Declares the entries of a section (or of a list's items); Obj is the
/// object its keys bind to.
template <class Obj>
class Section {
 public:
  explicit Section(Entry& e) : e_(e) {}

  Section& doc(std::string d) {
    e_.doc = std::move(d);
    return *this;
  }

  /// A key bound to `m`: a member pointer of Obj or an accessor T& (Obj&).
  template <class M>
  Key<Obj, detail::stored_t<Obj, M>> key(std::string name, M m) {
    using S = detail::stored_t<Obj, M>;
    static_assert(!std::is_enum_v<S>, "an enum key is a choice()");
    return Key<Obj, S>(bind<S>(add(detail::type_of<S>(), std::move(name)), m));
  }

  /// A choice key: its words and the enum values they stand for.
  template <class M>
  Key<Obj, detail::stored_t<Obj, M>> choice(std::string name, M m,
                                            std::vector<Choice<detail::stored_t<Obj, M>>> words) {
    using S = detail::stored_t<Obj, M>;
    Entry& e = add(Type::Choice, std::move(name));
    for (const auto& w : words) e.words.push_back({w.word, static_cast<std::int64_t>(w.value), w.doc});
    return Key<Obj, S>(bind<S>(e, m));
  }

  /// A section whose keys bind to the same object.
  Section<Obj> section(std::string name) { return Section<Obj>(add(Type::Section, std::move(name))); }

  /// A section whose keys bind to the member (or accessor result) `m`.
  template <class M>
  Section<detail::stored_t<Obj, M>> section(std::string name, M m) {
    Entry& e = add(Type::Section, std::move(name));
    e.enter = [m](void* o) -> void* { return &std::invoke(m, *static_cast<Obj*>(o)); };
    return Section<detail::stored_t<Obj, M>>(e);
  }

  /// A list of mappings into the std::vector `m`; the returned section
  /// declares the keys of each item.
  template <class M>
  Section<typename detail::stored_t<Obj, M>::value_type> list(std::string name, M m, std::string expect) {
    Entry& e = add(Type::List, std::move(name));
    e.expect = std::move(expect);
    e.enter = [m](void* o) -> void* { return &std::invoke(m, *static_cast<Obj*>(o)).emplace_back(); };
    return Section<typename detail::stored_t<Obj, M>::value_type>(e);
  }
  /// A list: needs at least n items (the list is required when n > 0).
  Section& at_least(std::size_t n) {
    e_.min_items = n;
    return *this;
  }
  /// A list: its items as shown in cases/reference.yaml (YAML text, "- ..." lines).
  Section& example(std::string yaml) {
    e_.example = std::move(yaml);
    return *this;
  }

  /// A check across the keys declared before it: f(c) or f(c, obj) -> Issue;
  /// `doc` states the rule, for the documentation.
  template <class F>
  Section& check(F f, std::string doc) {
    Entry& e = add(Type::Check, "");
    e.check = [f](const CaseConfig& c, const void* o) {
      return detail::call(f, c, *static_cast<const Obj*>(o));
    };
    e.doc = std::move(doc);
    return *this;
  }

 private:
  Entry& add(Type t, std::string name) {
    e_.children.push_back(std::make_unique<Entry>());
    Entry& e = *e_.children.back();
    e.type = t;
    e.name = std::move(name);
    return e;
  }
  template <class S, class M>
  static Entry& bind(Entry& e, M m) {
    const Entry* self = &e;
    e.store = [m, self](void* o, const Value& v) {
      std::invoke(m, *static_cast<Obj*>(o)) = detail::from_value<S>(v, *self);
    };
    return e;
  }

  Entry& e_;
};

/// Reads `doc` into `c` by the schema `root` (whose object is the CaseConfig).
/// Throws ConfigError "FILE:LINE: key 'PATH': WHAT" ("FILE: --set PATH: key
/// ..." for a value from --set). `overridden`: the key paths given by --set.
void parse(const Entry& root, const YAML::Node& doc, const std::string& file,
           const std::set<std::string>& overridden, CaseConfig& c);

/// Applies one --set "key.path=value" (value parsed as YAML; list elements by
/// index) to the document before parse(); records the path in `overridden`.
void apply_override(YAML::Node& doc, const std::string& file, const std::string& spec,
                    std::set<std::string>& overridden);

/// cases/reference.yaml: the root's doc, then every entry with its doc, type,
/// unit, default and range, and a value (its example, else its default).
/// `resolved`: the resolved parameters of an earlier pass, to show derived
/// defaults; null shows none.
std::string reference_yaml(const Entry& root, const YAML::Node* resolved);

/// docs/case_keys.md: `intro`, then one table row per key, section and list,
/// then the checks across keys.
std::string markdown(const Entry& root, const std::string& intro);

/// The schema of a case: every key (src/config/case_schema.cpp). Built once.
const Entry& case_schema();

}  // namespace sph::schema
