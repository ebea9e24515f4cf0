#include "src/core/csv.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/core/text_input.h"

namespace orosim::core {

int CsvTable::findColumn(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::column(const std::string& name, const std::string& what) const {
  const int c = findColumn(name);
  if (c < 0) {
    std::string list;
    for (const std::string& s : columns) list += (list.empty() ? "" : ", ") + s;
    throw InputError(what + ": no column '" + name + "' (columns: " + list + ")");
  }
  return c;
}

std::vector<double> CsvTable::columnValues(const std::string& name, const std::string& what) const {
  const int c = column(name, what);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r.at(c));
  return v;
}

std::string CsvTable::metadata(const std::string& key) const {
  const std::string k = lowerAscii(key);
  for (const std::string& c : comments) {
    const std::size_t p = c.find_first_of(":=");
    if (p == std::string::npos) continue;
    if (lowerAscii(trim(std::string_view(c).substr(0, p))) == k) return std::string(trim(std::string_view(c).substr(p + 1)));
  }
  return "";
}

void CsvTable::addColumn(const std::string& name, const std::vector<double>& values) {
  if (!columns.empty() && values.size() != rows.size())
    throw std::invalid_argument("CsvTable::addColumn: column '" + name + "' has " + std::to_string(values.size()) +
                                " values, the table has " + std::to_string(rows.size()) + " rows");
  if (columns.empty()) rows.assign(values.size(), {});
  columns.push_back(name);
  for (std::size_t r = 0; r < values.size(); ++r) rows[r].push_back(values[r]);
}

namespace {

// Splits one line into fields; quotes are removed. Throws on an unterminated quote.
std::vector<std::string> splitFields(std::string_view line, const LineReader& reader) {
  std::vector<std::string> out;
  std::string cur;
  std::size_t i = 0;
  for (;;) {
    // Leading blanks, then either a quoted field or a plain one.
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    cur.clear();
    if (i < line.size() && line[i] == '"') {
      const std::size_t open = i++;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            cur += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        cur += line[i++];
      }
      if (!closed) throw reader.error("field " + std::to_string(out.size() + 1) + ": unterminated quote at character " +
                                      std::to_string(open + 1));
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',')
        throw reader.error("field " + std::to_string(out.size() + 1) + ": unexpected text after the closing quote");
    } else {
      const std::size_t b = i;
      while (i < line.size() && line[i] != ',') ++i;
      cur = std::string(trim(line.substr(b, i - b)));
      if (cur.find('"') != std::string::npos)
        throw reader.error("field " + std::to_string(out.size() + 1) + ": stray '\"' inside an unquoted field");
    }
    out.push_back(cur);
    if (i >= line.size()) break;
    ++i;  // ','
  }
  return out;
}

// Quote when the reader would otherwise split, trim, strip a BOM or see a comment.
bool needsQuotes(const std::string& s) {
  return s.empty() || s.find_first_of(",\"#") != std::string::npos || trim(s).size() != s.size() ||
         s.compare(0, 3, "\xEF\xBB\xBF") == 0;
}

}  // namespace

CsvTable parseCsv(const std::string& text, const std::string& name) {
  CsvTable t;
  std::string body = text;
  if (body.compare(0, 3, "\xEF\xBB\xBF") == 0) body.erase(0, 3);
  LineReader reader(std::move(body), name);
  std::string_view line;
  bool haveHeader = false;
  while (reader.next(line)) {
    const std::string_view tl = trim(line);
    if (tl.empty()) continue;
    if (tl[0] == '#') {
      t.comments.emplace_back(trim(tl.substr(1)));
      continue;
    }
    const std::vector<std::string> fields = splitFields(line, reader);
    if (!haveHeader) {
      std::set<std::string> seen;
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty()) throw reader.error("header: column " + std::to_string(c + 1) + " has an empty name");
        if (!seen.insert(fields[c]).second) throw reader.error("header: duplicate column name '" + fields[c] + "'");
      }
      t.columns = fields;
      haveHeader = true;
      continue;
    }
    if (fields.size() != t.columns.size())
      throw reader.error("row has " + std::to_string(fields.size()) + " values, expected " + std::to_string(t.columns.size()) +
                         " (one per column of the header)");
    std::vector<double> row(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string col = "column " + std::to_string(c + 1) + " ('" + t.columns[c] + "')";
      if (fields[c].empty()) throw reader.error(col + ": empty value, expected a finite number");
      if (!parseFiniteDouble(fields[c], row[c]))
        throw reader.error(col + ": expected a finite number, found '" + fields[c].substr(0, 40) + "'");
    }
    t.rows.push_back(std::move(row));
    t.rowLines.push_back(reader.lineNumber());
  }
  if (!haveHeader) throw InputError(name, reader.lineNumber(), "no header row (expected comma-separated column names)");
  return t;
}

CsvTable readCsv(const std::string& path) { return parseCsv(readFileBytes(path), path); }

std::string formatCsv(const CsvTable& t) {
  if (t.columns.empty()) throw InputError("CSV table to write: no columns");
  std::set<std::string> seen;
  for (const std::string& c : t.columns) {
    if (c.empty()) throw InputError("CSV table to write: a column has an empty name");
    if (c.find_first_of("\r\n") != std::string::npos) throw InputError("CSV table to write: column name holds a line break");
    if (!seen.insert(c).second) throw InputError("CSV table to write: duplicate column '" + c + "'");
  }
  std::string s;
  for (const std::string& c : t.comments) {
    if (c.find_first_of("\r\n") != std::string::npos) throw InputError("CSV table to write: a comment holds a line break");
    s += c.empty() ? "#\n" : "# " + c + "\n";
  }
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (c) s += ',';
    const std::string& n = t.columns[c];
    if (!needsQuotes(n)) {
      s += n;
      continue;
    }
    s += '"';
    for (char ch : n) s += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    s += '"';
  }
  s += '\n';
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    if (row.size() != t.columns.size())
      throw InputError("CSV table to write: row " + std::to_string(r) + " has " + std::to_string(row.size()) +
                       " values, expected " + std::to_string(t.columns.size()));
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (!std::isfinite(row[c]))
        throw InputError("CSV table to write: row " + std::to_string(r) + ", column '" + t.columns[c] + "' is not finite");
      if (c) s += ',';
      appendDouble(s, row[c]);
    }
    s += '\n';
  }
  return s;
}

void writeCsv(const std::string& path, const CsvTable& table) { writeFileAtomic(path, formatCsv(table)); }

}  // namespace orosim::core
