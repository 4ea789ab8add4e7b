#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/arm.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_arm(py::module_& m) {
  py::enum_<Elbow>(m, "Elbow", "IK branch of a two-link arm: the sign of beta")
      .value("Positive", Elbow::Positive, "beta > 0")
      .value("Negative", Elbow::Negative, "beta < 0");
  py::class_<ArmParams>(m, "ArmParams", "Geometry of a planar two-link arm (3.12), angles from its own +y axis")
      .def(py::init<>(), "Performer MK2 links at the origin, not mirrored, elbow beta > 0")
      .def(py::init([](double l2, double l3, const Eigen::Vector2d& base, bool mirrored, Elbow elbow) {
             return ArmParams{l2, l3, base, mirrored, elbow};
           }),
           py::arg("l2_m"), py::arg("l3_m"), py::arg("base_m"), py::arg("mirrored") = false,
           py::arg("elbow") = Elbow::Positive, "An arm from its link lengths (m), base (m), mirroring and elbow")
      .def_readwrite("l2_m", &ArmParams::l2_m, "first link length (m)")
      .def_readwrite("l3_m", &ArmParams::l3_m, "second link length (m)")
      .def_readwrite("base_m", &ArmParams::base_m, "base in the common frame (m)")
      .def_readwrite("mirrored", &ArmParams::mirrored, "x axis along the common -X (robot B)")
      .def_readwrite("elbow", &ArmParams::elbow, "IK branch kept")
      .def("validate", &ArmParams::validate, py::arg("name") = "arm", "Raise InputError for a bad geometry");
  m.def("performer_mk2", &performer_mk2, "Performer MK2 of Table 3.1 (robot A): 0.27 m, 0.23 m at the origin");
  m.def("performer_mk3", &performer_mk3,
        "Performer MK3 of Table 3.1 (robot B): 0.25 m, 0.215 m, mirrored, base (0.5, 0) m");
  py::class_<Arm>(m, "Arm", "Planar two-link arm on a KDL chain with a closed-form IK (3.14)")
      .def(py::init<const ArmParams&>(), py::arg("params"), "Build the KDL chain of an arm")
      .def_property_readonly("params", &Arm::params, "the geometry")
      .def("fk", &Arm::fk, py::arg("q_rad"), "End effector in the common frame, closed form (m)")
      .def("fk_local", &Arm::fk_local, py::arg("q_rad"), "End effector in the arm's own frame by (3.12) (m)")
      .def("fk_kdl", &Arm::fk_kdl, py::arg("q_rad"), "End effector in the common frame through KDL (m)")
      .def("jacobian", &Arm::jacobian, py::arg("q_rad"), "d(X, Y)/d(alpha, beta) in the common frame through KDL")
      .def(
          "ik",
          [](const Arm& a, const Eigen::Vector2d& p) -> py::object {
            Eigen::Vector2d q;
            if (!a.ik(p, q)) return py::none();
            return py::cast(q);
          },
          py::arg("p_common"), "Closed-form IK (3.14, atan2) on the elbow branch; None if unreachable")
      .def("ik_kdl", &Arm::ik_kdl, py::arg("p_common"), py::arg("q_init"), "KDL LMA IK from q_init, for cross-checks")
      .def("manipulability", &Arm::manipulability, py::arg("p_common"), "|sin(beta)| at p; -1 if unreachable")
      .def("workspace_radii", &Arm::workspace_radii, "inner and outer reach (m)")
      .def("require_regular", &Arm::require_regular, py::arg("p_common"), py::arg("min_sin_beta"), py::arg("what"),
           "Raise InputError unless p is reachable away from singularities");
}

}  // namespace servotraj::bindings
