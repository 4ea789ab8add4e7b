#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "servotraj/csv_text.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_csv_text(py::module_& m) {
  m.def(
      "csv_rows",
      [](const Eigen::Ref<const CsvRows>& data, int significant_digits) {
        return py::bytes(csv_rows(data, significant_digits));
      },
      py::arg("data"), py::arg("significant_digits"),
      "Rows of a C-contiguous float64 (n, k) array as CSV bytes, every value as printf('%.*g') writes it "
      "(nan as 'nan'), ',' between values, '\\n' after each row");
}

}  // namespace servotraj::bindings
