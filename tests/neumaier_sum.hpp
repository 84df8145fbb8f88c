// Neumaier's compensated sum, for the conservation checks of the refine and
// merge tests (totals to round-off over thousands of terms).
#pragma once

#include <cmath>

namespace sph::testing {

struct Sum {
  double s = 0, c = 0;
  void add(double x) {
    const double t = s + x;
    c += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
    s = t;
  }
  double value() const { return s + c; }
};

}  // namespace sph::testing
