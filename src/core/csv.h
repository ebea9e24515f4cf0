// Numeric CSV tables: '#' comment lines (kept, in order, as metadata such as "unit: mm"),
// one header row of column names, then rows of finite numbers separated by commas. Fields
// may be double-quoted ("a, b" with "" for a quote). Blank lines are skipped. Values are
// written with %.17g, so a table round-trips exactly.
#pragma once
#include <string>
#include <vector>

namespace orosim::core {

struct CsvTable {
  std::vector<std::string> comments;       // comment text without the '#' (trimmed), in file order
  std::vector<std::string> columns;        // column names
  std::vector<std::vector<double>> rows;   // rows[r][c], every row has columns.size() values
  std::vector<int> rowLines;               // source line of each row when parsed (for messages)

  std::size_t numRows() const { return rows.size(); }
  std::size_t numColumns() const { return columns.size(); }
  // Index of a column; -1 when absent.
  int findColumn(const std::string& name) const;
  // Index of a column; throws InputError "WHAT: no column 'NAME' (columns: ...)" when absent.
  int column(const std::string& name, const std::string& what = "CSV table") const;
  // All values of one column (throws as column()).
  std::vector<double> columnValues(const std::string& name, const std::string& what = "CSV table") const;
  // Value of the first comment "KEY: VALUE" (or "KEY = VALUE"), key case-insensitive; "" if none.
  std::string metadata(const std::string& key) const;
  // Appends a column; throws std::invalid_argument if sizes disagree with existing rows.
  void addColumn(const std::string& name, const std::vector<double>& values);
};

// Parse from memory; `name` stands for the file in messages ("FILE:LINE: column C ('x'): ...").
CsvTable parseCsv(const std::string& text, const std::string& name);
CsvTable readCsv(const std::string& path);

// Text form; throws InputError if rows have the wrong length, a value is not finite, a
// comment holds a line break or a column name is empty or duplicated.
std::string formatCsv(const CsvTable& table);
void writeCsv(const std::string& path, const CsvTable& table);  // atomic

}  // namespace orosim::core
