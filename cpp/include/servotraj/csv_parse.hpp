#pragma once
//! \file csv_parse.hpp
//! trajectory.csv read back fast: the rows csv_rows writes, parsed without Python's line splitting
//! and numpy's tokenizer (a whole program's 5 M rows took np.loadtxt about 20 s).

#include <Eigen/Core>
#include <string_view>

#include "servotraj/csv_text.hpp"

namespace servotraj {

//! How many rows csv_parse_rows reads from `text`: its '\n's, plus one for a last line without one.
Eigen::Index csv_line_count(std::string_view text);

//! Parse `text` (csv_line_count(text) lines) into `out` (that many rows, one column per field) when
//! every line is as csv_rows writes it: exactly out.cols() fields joined by ',', each "nan", "inf",
//! "-inf" or a decimal number of [-]digits[.digits][e[+-]digits] that std::from_chars reads whole and
//! in range, lines ended by '\n'. Returns false at the first line that is anything else (a blank
//! line, a space, '\r', '+', a ragged row, another spelling of a number, ...), `out` then holding
//! garbage: the caller reads such text its general way, with its messages. Decimal text is read
//! correctly rounded, as strtod and Python's float read it, so the values are those to the bit.
bool csv_parse_rows(std::string_view text, Eigen::Ref<CsvRows> out);

}  // namespace servotraj
