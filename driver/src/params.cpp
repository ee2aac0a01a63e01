#include "leapcast/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "leapcast/volume.hpp"

namespace leapcast {

namespace {

std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string or_list(const std::vector<std::string>& words) {
  std::string s;
  for (size_t i = 0; i < words.size(); ++i) {
    s += i == 0 ? "" : (i + 1 == words.size() ? (words.size() > 2 ? ", or " : " or ") : ", ");
    s += words[i];
  }
  return s;
}

std::string range_text(const ParamSpec& s) {
  const bool has_lo = std::isfinite(s.lo), has_hi = std::isfinite(s.hi);
  if (has_lo && has_hi) {
    return std::string(s.lo_open ? " in (" : " in [") + number_text(s.lo) + ", " +
           number_text(s.hi) + "]";
  }
  if (has_lo) return std::string(s.lo_open ? " > " : " >= ") + number_text(s.lo);
  if (has_hi) return " <= " + number_text(s.hi);
  return "";
}

const char* type_text(ParamType t) {
  switch (t) {
    case ParamType::kInt:
      return "integer";
    case ParamType::kNumber:
      return "number";
    case ParamType::kSwitch:
      return "switch";
    case ParamType::kChoice:
      return "choice";
    case ParamType::kText:
      return "text";
  }
  return "text";
}

bool in_range(const ParamSpec& s, double v) {
  return (s.lo_open ? v > s.lo : v >= s.lo) && v <= s.hi;
}

}  // namespace

std::string ParamSpec::valid() const {
  switch (type) {
    case ParamType::kInt:
      return "an integer" + range_text(*this);
    case ParamType::kNumber:
      return "a number" + range_text(*this);
    case ParamType::kSwitch:
      return "on or off";
    case ParamType::kChoice:
      return or_list(choices);
    case ParamType::kText:
      return "text";
  }
  return "text";
}

std::optional<bool> parse_switch(const std::string& text) {
  if (text == "on" || text == "1" || text == "true") return true;
  if (text == "off" || text == "0" || text == "false") return false;
  return std::nullopt;
}

namespace {

ParamSpec declared(std::string name, ParamType type, std::string fallback, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = type;
  s.fallback = std::move(fallback);
  s.doc = std::move(doc);
  return s;
}

}  // namespace

ParamSpec int_param(std::string name, int fallback, double lo, double hi, std::string doc) {
  ParamSpec s =
      declared(std::move(name), ParamType::kInt, std::to_string(fallback), std::move(doc));
  s.lo = lo;
  s.hi = hi;
  return s;
}

ParamSpec number_param(std::string name, double fallback, double lo, double hi, std::string doc,
                       bool lo_open) {
  ParamSpec s =
      declared(std::move(name), ParamType::kNumber, number_text(fallback), std::move(doc));
  s.lo = lo;
  s.hi = hi;
  s.lo_open = lo_open;
  return s;
}

ParamSpec switch_param(std::string name, bool fallback, std::string doc) {
  return declared(std::move(name), ParamType::kSwitch, fallback ? "on" : "off", std::move(doc));
}

ParamSpec choice_param(std::string name, std::vector<std::string> choices, std::string doc) {
  ParamSpec s = declared(std::move(name), ParamType::kChoice,
                         choices.empty() ? "" : choices.front(), std::move(doc));
  s.choices = std::move(choices);
  return s;
}

ParamSpec text_param(std::string name, std::string fallback, std::string doc) {
  return declared(std::move(name), ParamType::kText, std::move(fallback), std::move(doc));
}

std::vector<std::string> param_names(const std::vector<ParamSpec>& specs) {
  std::vector<std::string> names;
  for (const ParamSpec& s : specs) names.push_back(s.name);
  return names;
}

std::string joined_names(const std::vector<ParamSpec>& specs) {
  std::string s;
  for (const ParamSpec& p : specs) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}

std::string params_markdown(const std::vector<ParamSpec>& specs) {
  std::string md = "| name | type | default | valid | what |\n|---|---|---|---|---|\n";
  for (const ParamSpec& s : specs) {
    md += "| `" + s.name + "` | " + type_text(s.type) + " | " +
          (s.fallback.empty() ? "" : "`" + s.fallback + "`") + " | " + s.valid() + " | " + s.doc +
          " |\n";
  }
  return md;
}

ParamDict::ParamDict(std::string backend, std::vector<ParamSpec> specs,
                     const std::map<std::string, std::string>& values)
    : backend_(std::move(backend)), specs_(std::move(specs)), values_(values) {
  for (const auto& given : values_) {
    // A plain reference, not a structured binding: clang 14 (the fuzz build) cannot capture one.
    const std::string& name = given.first;
    const bool known = std::any_of(specs_.begin(), specs_.end(),
                                   [&](const ParamSpec& s) { return s.name == name; });
    if (!known) {
      fail("unknown parameter '" + name + "' (valid: " + joined_names(specs_) + ")");
    }
  }
}

void ParamDict::fail(const std::string& message) const {
  throw InputError(backend_ + ": " + message);
}

bool ParamDict::has(const std::string& name) const {
  return values_.count(name) != 0;
}

const ParamSpec& ParamDict::spec(const std::string& name, ParamType type) const {
  for (const ParamSpec& s : specs_) {
    if (s.name == name) {
      if (s.type != type) {
        throw std::logic_error(backend_ + ": parameter " + name + " read as the wrong type");
      }
      return s;
    }
  }
  throw std::logic_error(backend_ + ": parameter " + name + " is not declared");
}

std::string ParamDict::raw(const std::string& name, ParamType type) const {
  const ParamSpec& s = spec(name, type);
  used_.insert(name);
  const auto it = values_.find(name);
  return it == values_.end() ? s.fallback : it->second;
}

int ParamDict::get_int(const std::string& name) const {
  const std::string v = raw(name, ParamType::kInt);
  const ParamSpec& s = spec(name, ParamType::kInt);
  int out = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
  if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || !in_range(s, out)) {
    fail(name + " must be " + s.valid() + ", got '" + v + "'");
  }
  return out;
}

double ParamDict::get_number(const std::string& name) const {
  const std::string v = raw(name, ParamType::kNumber);
  const ParamSpec& s = spec(name, ParamType::kNumber);
  double out = 0.0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
  if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || !std::isfinite(out) ||
      !in_range(s, out)) {
    fail(name + " must be " + s.valid() + ", got '" + v + "'");
  }
  return out;
}

bool ParamDict::get_switch(const std::string& name) const {
  const std::string v = raw(name, ParamType::kSwitch);
  if (const std::optional<bool> on = parse_switch(v)) return *on;
  fail(name + " must be " + kSwitchSpellings + ", got '" + v + "'");
}

std::string ParamDict::get_choice(const std::string& name) const {
  std::string v = raw(name, ParamType::kChoice);
  const ParamSpec& s = spec(name, ParamType::kChoice);
  // A choice between on, off and others ("packets" = on, leap, off) takes every switch spelling.
  const auto offers = [&](const char* c) {
    return std::find(s.choices.begin(), s.choices.end(), c) != s.choices.end();
  };
  if (const std::optional<bool> on = parse_switch(v); on && offers(*on ? "on" : "off")) {
    v = *on ? "on" : "off";
  }
  if (std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end()) {
    fail(name + " must be " + s.valid() + ", got '" + v + "'");
  }
  return v;
}

std::string ParamDict::get_text(const std::string& name) const {
  return raw(name, ParamType::kText);
}

void ParamDict::report_unused() const {
  for (const auto& [name, value] : values_) {
    if (!used_.count(name)) {
      throw std::logic_error(backend_ + ": parameter " + name + " is declared but never read");
    }
  }
}

}  // namespace leapcast
