// Reports built from records: one list of columns (name, label, unit, formats, getter) per record
// type drives that record's CSV, its Markdown table and its console line, so that a new metric is
// one more entry in one list and the CSV header can never drift from its values.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace leapcast::app {

using ReportValue = std::variant<double, std::string>;

// How a column shows on the console line of a record.
enum class Console { kNo, kValue, kLabelled };

template <class R>
struct Column {
  const char* name;   // CSV header
  const char* label;  // Markdown header and console label
  const char* unit;   // after the value on the console ("" none)
  const char* csv;    // printf format of the value in the CSV; "" not in the CSV
  const char* md;     // printf format in Markdown and on the console; "" not shown there
  Console console;
  std::function<ReportValue(const R&)> get;
};

// The value in a printf format taking one double or one string. A format "yes|no" (any text
// with a '|') picks its first word for a non-zero number, its second for zero.
inline std::string format_value(const char* format, const ReportValue& v) {
  const std::string f = format;
  const size_t bar = f.find('|');
  if (bar != std::string::npos) {
    const bool yes = std::holds_alternative<double>(v) && std::get<double>(v) != 0.0;
    return yes ? f.substr(0, bar) : f.substr(bar + 1);
  }
  char buf[160];
  if (const double* d = std::get_if<double>(&v)) {
    std::snprintf(buf, sizeof buf, format, *d);
  } else {
    std::snprintf(buf, sizeof buf, format, std::get<std::string>(v).c_str());
  }
  return buf;
}

template <class R>
std::string csv_table(const std::vector<Column<R>>& columns, const std::vector<R>& rows) {
  std::string out, sep;
  for (const Column<R>& c : columns) {
    if (*c.csv) out.append(std::exchange(sep, ",")).append(c.name);
  }
  out += "\n";
  for (const R& r : rows) {
    sep.clear();
    for (const Column<R>& c : columns) {
      if (*c.csv) out.append(std::exchange(sep, ",")).append(format_value(c.csv, c.get(r)));
    }
    out += "\n";
  }
  return out;
}

template <class R>
std::string markdown_table(const std::vector<Column<R>>& columns, const std::vector<R>& rows) {
  std::string head = "|", rule = "|";
  for (const Column<R>& c : columns) {
    if (!*c.md) continue;
    head.append(" ").append(c.label).append(" |");
    rule += "---|";
  }
  std::string out = head + "\n" + rule + "\n";
  for (const R& r : rows) {
    out += "|";
    for (const Column<R>& c : columns) {
      if (*c.md) out.append(" ").append(format_value(c.md, c.get(r))).append(" |");
    }
    out += "\n";
  }
  return out;
}

// One line: the kValue columns (value and unit), a colon, then "label value unit" for each
// kLabelled column, comma separated.
template <class R>
std::string console_line(const std::vector<Column<R>>& columns, const R& r) {
  std::string keys, values;
  for (const Column<R>& c : columns) {
    if (c.console == Console::kNo) continue;
    std::string v = format_value(c.md, c.get(r));
    if (*c.unit) v.append(" ").append(c.unit);
    if (c.console == Console::kValue) {
      keys.append(keys.empty() ? "" : " ").append(v);
    } else {
      values.append(values.empty() ? "" : ", ").append(c.label).append(" ").append(v);
    }
  }
  return keys + ": " + values;
}

}  // namespace leapcast::app
