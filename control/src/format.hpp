#pragma once

// Text for error messages and describe(): a vector as "[a, b, c]".

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace robosync::control::detail {

inline std::string format_vector(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os << '[';
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (k > 0) os << ", ";
    os << v[k];
  }
  os << ']';
  return os.str();
}

}  // namespace robosync::control::detail
