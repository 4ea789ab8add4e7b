#pragma once
// numpy <-> std::vector conversions shared by the bindings (a copy each way, no logic).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

namespace servotraj::bindings {

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

inline std::vector<double> to_vector(const DoubleArray& a) {
  // c_style | forcecast guarantees one contiguous block of doubles, whatever the shape.
  const double* p = a.data();
  return std::vector<double>(p, p + a.size());
}

inline pybind11::array_t<double> to_array(const std::vector<double>& v) {
  pybind11::array_t<double> a(static_cast<pybind11::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace servotraj::bindings
