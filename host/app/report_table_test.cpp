#include "report_table.hpp"

#include <gtest/gtest.h>

namespace leapcast::app {
namespace {

struct Row {
  std::string name;
  double ms = 0.0;
  bool same = false;
};

const std::vector<Column<Row>> kColumns = {
    {"name", "data", "", "%s", "%s", Console::kValue, [](const Row& r) { return r.name; }},
    {"median_ms", "time", "ms", "%.3f", "%.1f", Console::kLabelled,
     [](const Row& r) { return r.ms; }},
    {"", "md only", "", "", "%.0f", Console::kNo, [](const Row& r) { return 2 * r.ms; }},
    {"same", "same image", "", "%.0f", "yes|no", Console::kLabelled,
     [](const Row& r) { return double(r.same); }},
};

TEST(ReportTable, OneColumnListWritesCsvMarkdownAndConsole) {
  const std::vector<Row> rows = {{"pipe", 1.23456, true}, {"colon", 10.0, false}};
  EXPECT_EQ(csv_table(kColumns, rows), "name,median_ms,same\npipe,1.235,1\ncolon,10.000,0\n");
  EXPECT_EQ(markdown_table(kColumns, rows),
            "| data | time | md only | same image |\n|---|---|---|---|\n"
            "| pipe | 1.2 | 2 | yes |\n| colon | 10.0 | 20 | no |\n");
  EXPECT_EQ(console_line(kColumns, rows[0]), "pipe: time 1.2 ms, same image yes");
}

}  // namespace
}  // namespace leapcast::app
