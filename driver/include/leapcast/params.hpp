// Backend parameters (RendererOptions::params): each backend declares the parameters it takes,
// with type, default, range or choices and a one-line doc, and reads them through one typed
// dictionary. So every backend accepts the same spellings, reports a bad value in one format, and
// the lists of names in param_names(), `leapcast params` and docs/params.md come from the
// declarations (in the spirit of pbrt-v4's ParameterDictionary).
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace leapcast {

enum class ParamType {
  kInt,     // a whole number in [lo, hi]
  kNumber,  // a finite number in [lo, hi] ((lo, hi] when lo_open)
  kSwitch,  // on/off, 1/0 or true/false
  kChoice,  // one of `choices`
  kText,    // any text (a path, or a value the backend parses itself, such as "16x16")
};

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kText;
  std::string fallback;  // the default as text; "" when absence means something else (see doc)
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  std::vector<std::string> choices;
  std::string doc;

  // What a valid value looks like: "an integer in [1, 8]", "on or off", "tiles or interleaved".
  std::string valid() const;
};

// The one rule for switch spellings: on, 1 and true are on; off, 0 and false are off; anything
// else is nullopt. Switch parameters and choices that offer on and off read their values through
// it, and so do the design-space sweep's switch axes.
std::optional<bool> parse_switch(const std::string& text);
// What a switch takes, as the errors say it.
inline constexpr const char* kSwitchSpellings = "on or off (or 1/0, true/false)";

// Declaration helpers, so a backend's table reads as one line per parameter.
ParamSpec int_param(std::string name, int fallback, double lo, double hi, std::string doc);
ParamSpec number_param(std::string name, double fallback, double lo, double hi, std::string doc,
                       bool lo_open = false);
ParamSpec switch_param(std::string name, bool fallback, std::string doc);
ParamSpec choice_param(std::string name, std::vector<std::string> choices, std::string doc);
ParamSpec text_param(std::string name, std::string fallback, std::string doc);

// The names of `specs`, in declaration order, and as one comma-separated list.
std::vector<std::string> param_names(const std::vector<ParamSpec>& specs);
std::string joined_names(const std::vector<ParamSpec>& specs);
// A Markdown table of `specs` (name, type, default, valid values, doc), for docs/params.md.
std::string params_markdown(const std::vector<ParamSpec>& specs);

// A backend's given parameters checked against its declarations. Errors are InputErrors worded
// "<backend>: unknown parameter 'x' (valid: a, b, ...)" and "<backend>: x must be <valid>, got
// 'v'". Getters return the given value or the declared default.
class ParamDict {
 public:
  // Throws for a name that is not declared.
  ParamDict(std::string backend, std::vector<ParamSpec> specs,
            const std::map<std::string, std::string>& values);

  bool has(const std::string& name) const;  // given explicitly
  int get_int(const std::string& name) const;
  double get_number(const std::string& name) const;
  bool get_switch(const std::string& name) const;
  std::string get_choice(const std::string& name) const;
  std::string get_text(const std::string& name) const;

  // An InputError in the dictionary's format, for a rule between parameters or a value the
  // backend parses itself: "<backend>: <message>".
  [[noreturn]] void fail(const std::string& message) const;
  const std::string& backend() const { return backend_; }
  const std::vector<ParamSpec>& specs() const { return specs_; }

  // Throws std::logic_error naming any given parameter no getter read: a declared parameter the
  // backend forgot to apply, which would otherwise be accepted and silently ignored.
  void report_unused() const;

 private:
  const ParamSpec& spec(const std::string& name, ParamType type) const;
  std::string raw(const std::string& name, ParamType type) const;

  std::string backend_;
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> used_;
};

}  // namespace leapcast
