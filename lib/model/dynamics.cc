#include "perchland/model/dynamics.h"

#include <cmath>

namespace perchland {

double CriticalAngleOfAttack(const AircraftParams& p, double lo, double hi) {
  // Scan for the first local maximum, then refine it by golden-section search.
  const int n = 2000;
  const double h = (hi - lo) / n;
  int k = 1;
  while (k < n && !(LiftCoefficient(p, lo + k * h) >= LiftCoefficient(p, lo + (k - 1) * h) &&
                    LiftCoefficient(p, lo + k * h) > LiftCoefficient(p, lo + (k + 1) * h))) {
    ++k;
  }
  double a = lo + (k - 1) * h, b = lo + (k + 1) * h;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  while (b - a > 1e-12) {
    if (LiftCoefficient(p, c) > LiftCoefficient(p, d)) {
      b = d;
    } else {
      a = c;
    }
    c = b - r * (b - a);
    d = a + r * (b - a);
  }
  return 0.5 * (a + b);
}

}  // namespace perchland
