#pragma once
//! \file csv_text.hpp
//! Sampled plans as CSV text, fast: a whole program's trajectory.csv has millions of rows, which
//! printf-style formatting row by row (numpy's savetxt) writes at about 1 s per 100 000.

#include <Eigen/Core>
#include <string>

namespace servotraj {

//! Row-major samples, one row per CSV line.
using CsvRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

//! The rows of `data` as CSV text: every value exactly as printf("%.*g", significant_digits) writes
//! it (shortest-exact digits by std::to_chars), NaN as "nan" and infinities as "inf" / "-inf" (as
//! Python's % formatting writes them), ',' between values and '\n' after every row. Throws
//! InvalidInput unless 1 <= significant_digits <= 17.
std::string csv_rows(const Eigen::Ref<const CsvRows>& data, int significant_digits);

}  // namespace servotraj
