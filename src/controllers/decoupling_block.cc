#include "omniform/controllers/decoupling_block.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omniform::controllers {

double ConditionNumber(const Block2& m) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const double frobenius2 = m.a * m.a + m.b * m.b + m.c * m.c + m.d * m.d;
  const double det = m.a * m.d - m.b * m.c;
  if (!std::isfinite(frobenius2) || !std::isfinite(det) || det == 0.0) return kInfinity;
  // σ_max² σ_min² = det², σ_max² + σ_min² = ‖m‖_F²; take σ_max² from the
  // stable root and σ_min² = det² / σ_max² to avoid cancellation.
  const double discriminant = std::max(0.0, frobenius2 * frobenius2 - 4.0 * det * det);
  const double sigma_max2 = 0.5 * (frobenius2 + std::sqrt(discriminant));
  const double sigma_min2 = det * det / sigma_max2;
  if (sigma_min2 <= 0.0) return kInfinity;
  return std::sqrt(sigma_max2 / sigma_min2);
}

double NormalizedConditionNumber(const Block2& m) {
  const double row0 = std::hypot(m.a, m.b);
  const double row1 = std::hypot(m.c, m.d);
  if (!(row0 > 0.0) || !(row1 > 0.0)) return std::numeric_limits<double>::infinity();
  return ConditionNumber({m.a / row0, m.b / row0, m.c / row1, m.d / row1});
}

Solution2 SolveBlock(const Block2& m, double r0, double r1) {
  const double inverse_det = 1.0 / (m.a * m.d - m.b * m.c);
  return {(m.d * r0 - m.b * r1) * inverse_det, (m.a * r1 - m.c * r0) * inverse_det};
}

}  // namespace omniform::controllers
