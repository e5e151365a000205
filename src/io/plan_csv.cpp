#include "kincal/io/plan_csv.hpp"

#include <sstream>

#include "kincal/io/measurement_csv.hpp"

namespace kincal {

std::string planToCsv(const PlanResult& plan, const KinematicModel& model) {
  std::ostringstream head;
  head.precision(6);
  head << "# kincal plan: " << plan.targets.size() << " poses for " << model.name << ", criterion "
       << planCriterionName(plan.criterion) << " = " << plan.criterion_value << ", k(J) "
       << plan.indices_own_scaling.condition << "\n";
  head << "# constraints: " << plan.constraints << "\n";
  head << "# x_mm, y_mm, z_mm are the NOMINAL TCP positions the model predicts at these joint\n";
  head << "# targets: measure each pose and replace them with the measured values before\n";
  head << "# calibrating.\n";
  return head.str() + measurementsToCsv(plan.targets, model);
}

}  // namespace kincal
