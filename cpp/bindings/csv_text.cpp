#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <string_view>

#include "bindings.hpp"
#include "servotraj/csv_parse.hpp"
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
  m.def(
      "csv_parse_rows",
      [](const py::buffer& text, Eigen::Index columns) -> py::object {
        const py::buffer_info info = text.request();
        if (info.ndim != 1 || info.itemsize != 1 || (info.ndim == 1 && info.strides[0] != 1))
          throw py::type_error("csv_parse_rows: text must be contiguous bytes");
        if (columns < 1) throw py::value_error("csv_parse_rows: columns must be at least 1");
        const std::string_view view(static_cast<const char*>(info.ptr), static_cast<std::size_t>(info.size));
        py::array_t<double, py::array::c_style> out({csv_line_count(view), columns});
        bool ok = false;
        {
          py::gil_scoped_release release;
          Eigen::Map<CsvRows> rows(out.mutable_data(), out.shape(0), out.shape(1));
          ok = csv_parse_rows(view, rows);
        }
        return ok ? py::object(out) : py::object(py::none());
      },
      py::arg("text"), py::arg("columns"),
      "The (n, columns) float64 array of CSV bytes as csv_rows writes them (every line 'columns' values, "
      "'\\n'-ended), read correctly rounded; None when any line is written otherwise (read it the general way)");
}

}  // namespace servotraj::bindings
