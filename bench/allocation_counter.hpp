// kincal benchmarks: counts heap allocations made through global operator new in this program,
// and the solver settings under which a calibration's allocations per iteration are counted.
//
//   const long before = allocationCount();
//   calibrate(model, data, parameters, runToLimit(21));   // exactly 21 iterations
//   const long made = allocationCount() - before;
#pragma once

#include "kincal/identify/levenberg_marquardt.hpp"

namespace kincal::bench {

/// Heap allocations (calls of any global operator new) since the program started.
long allocationCount();

/// Solver settings under which a calibration runs to `iterations`: every step short (a large
/// mu0, a small lambda) and no tolerance, so that two calibrations differ only in how many
/// iterations they make.
inline SolverOptions runToLimit(int iterations) {
  SolverOptions options;
  options.mu0 = 1e6;
  options.lambda = 1.01;
  options.cost_tolerance = 0.0;
  options.step_tolerance = 0.0;
  options.gradient_tolerance = 0.0;
  options.max_iterations = iterations;
  return options;
}

}  // namespace kincal::bench
