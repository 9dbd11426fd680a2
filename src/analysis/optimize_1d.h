#pragma once
// Golden-section search for the extremum of a function unimodal on [lo, hi].

#include <cmath>

namespace rolypoly::analysis {

struct Extremum {
  double x = 0.0;
  double value = 0.0;
};

template <class F>
Extremum golden_minimum(F&& f, double lo, double hi, double tolerance) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f(x1), f2 = f(x2);
  while (b - a > tolerance) {
    if (f1 <= f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - g * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + g * (b - a), f2 = f(x2);
    }
  }
  Extremum e{x1, f1};
  if (f2 < e.value) e = {x2, f2};
  // The ends are candidates too: a minimum at a bound (upright, a kink) is common here.
  if (const double fl = f(lo); fl < e.value) e = {lo, fl};
  if (const double fh = f(hi); fh < e.value) e = {hi, fh};
  return e;
}

template <class F>
Extremum golden_maximum(F&& f, double lo, double hi, double tolerance) {
  Extremum e = golden_minimum([&](double x) { return -f(x); }, lo, hi, tolerance);
  e.value = -e.value;
  return e;
}

}  // namespace rolypoly::analysis
