// adastab/structures/csv_table.hpp -- a small, strict reader for the vendored
// data tables (data/benchmark20/*.csv): a header line, then rows of
// comma-separated fields; a field may be double-quoted (commas inside quotes,
// "" for a quote). Blank lines are skipped; a trailing CR (CRLF files) is
// dropped.
//
// Strict on purpose: a row with a different number of fields than the header,
// an unterminated quote, a duplicate or missing column, or a number that does
// not parse completely is an error that names the file, the line and the
// column, so that a damaged data file never yields a silently wrong model.
//
// @throws adastab::InvalidArgument (argument "file") for a missing/unreadable
//         file and for every malformed content described above.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "adastab/core/error.hpp"

namespace adastab {
namespace structures {

class CsvTable {
 public:
  /// Reads `path`; see the header comment for the format and the errors.
  static CsvTable read(const std::string& path);

  const std::string& path() const noexcept { return path_; }
  std::size_t rows() const noexcept { return rows_.size(); }
  const std::vector<std::string>& header() const noexcept { return header_; }
  /// Line number (1-based, in the file) of data row `r`.
  int line_of(std::size_t r) const;

  /// Index of column `name`; throws when the file has no such column.
  std::size_t column(const std::string& name) const;

  /// Field (row r, column c) as text, surrounding blanks removed.
  std::string text(std::size_t r, std::size_t c) const;

  /// Field (row r, column c) as a finite number; throws naming file, line and
  /// column when it is empty, not a number or not finite.
  double number(std::size_t r, std::size_t c) const;

  /// "<path> line <n>", for messages of callers that check values.
  std::string where(int line_no) const;

 private:
  static std::string trim(const std::string& s);
  std::vector<std::string> split(const std::string& line, int line_no) const;

  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> line_numbers_;
};

}  // namespace structures
}  // namespace adastab
