#include "servotraj/text.hpp"

#include <sstream>

namespace servotraj {

std::string number_text(double value, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << value;
  return s.str();
}

std::string point_text(const Eigen::Vector2d& p, int digits, const char* unit) {
  std::ostringstream s;
  s.precision(digits);
  s << "(" << p.x() << ", " << p.y() << ")";
  if (unit[0] != '\0') s << " " << unit;
  return s.str();
}

std::string requirement_text(const char* name, double value, const char* need) {
  std::ostringstream s;
  s.precision(17);
  s << name << " must be " << need << ", got " << value;
  return s.str();
}

}  // namespace servotraj
