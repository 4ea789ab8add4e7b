#include "bindings.hpp"

#ifndef SERVOTRAJ_VERSION
#define SERVOTRAJ_VERSION "dev"
#endif

PYBIND11_MODULE(_core, m) {
  m.doc() = "servotraj C++ core: profiles, servo models, loci and planners";
  m.attr("__version__") = SERVOTRAJ_VERSION;
  namespace b = servotraj::bindings;
  b::bind_errors(m);
  b::bind_profile(m);
  b::bind_servo_model(m);
  b::bind_compensator(m);
  b::bind_arm(m);
  b::bind_locus(m);
  b::bind_quartic(m);
  b::bind_joint_servo(m);
  b::bind_mono_baseline(m);
  b::bind_coop(m);
  b::bind_time_optimal(m);
  b::bind_mintime(m);
  b::bind_coop_mintime(m);
  b::bind_csv_text(m);
}
