// The strict CSV reader of the vendored data tables
// (adastab/structures/csv_table.hpp): double-only, compiled once.
#include "adastab/structures/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

namespace adastab {
namespace structures {

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidArgument("file", "'" + path + "' cannot be opened (missing or unreadable)");
  CsvTable t;
  t.path_ = path;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = t.split(line, line_no);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j)
          if (fields[j] == fields[i])
            throw InvalidArgument("file", t.where(line_no) + ": duplicate column '" + fields[i] + "'");
      }
      t.header_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.header_.size()) {
      std::ostringstream m;
      m << t.where(line_no) << ": " << fields.size() << " fields, the header has "
        << t.header_.size();
      throw InvalidArgument("file", m.str());
    }
    t.rows_.push_back(std::move(fields));
    t.line_numbers_.push_back(line_no);
  }
  if (!have_header) throw InvalidArgument("file", "'" + path + "' is empty (no header line)");
  return t;
}

int CsvTable::line_of(std::size_t r) const { return line_numbers_.at(r); }

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw InvalidArgument("file", "'" + path_ + "' has no column '" + name + "'");
}

std::string CsvTable::text(std::size_t r, std::size_t c) const { return trim(rows_.at(r).at(c)); }

double CsvTable::number(std::size_t r, std::size_t c) const {
  const std::string s = text(r, c);
  const char* b = s.c_str();
  char* e = nullptr;
  errno = 0;
  const double v = std::strtod(b, &e);
  if (s.empty() || e == b || *e != '\0' || errno == ERANGE || !std::isfinite(v))
    throw InvalidArgument("file", where(line_of(r)) + ", column '" + header_.at(c) +
                                      "': '" + s + "' is not a finite number");
  return v;
}

std::string CsvTable::where(int line_no) const {
  return "'" + path_ + "' line " + std::to_string(line_no);
}

std::string CsvTable::trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return std::string();
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> CsvTable::split(const std::string& line, int line_no) const {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (quoted) throw InvalidArgument("file", where(line_no) + ": unterminated quoted field");
  out.push_back(trim(cur));
  return out;
}

}  // namespace structures
}  // namespace adastab
