#pragma once
// The 2×2 decoupling blocks of the feedback-linearized laws (eqs. 3, 13, 16,
// 21) and the singularity test every law applies before solving one.
//
// Every decoupling matrix of paper §III is block lower-triangular in 2×2
// blocks (one block per follower), so a law never forms a 4×4 inverse: it
// solves each block in closed form by Cramer's rule, after checking the
// block's condition number. A block found singular is reported, not inverted.

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

/// [[a, b], [c, d]] — rows are outputs, columns are (v, ω) of one robot.
struct Block2 {
  double a = 1.0, b = 0.0;
  double c = 0.0, d = 1.0;
};

/// 2-norm condition number σ_max / σ_min of `m`; +inf when σ_min = 0 (or the
/// entries are not finite). Closed form: σ² = (‖m‖_F² ± √(‖m‖_F⁴ − 4 det²)) / 2.
double ConditionNumber(const Block2& m);

/// Condition number of a block after its physical scales are removed: each
/// row divided by its Euclidean norm (a zero row gives +inf). Callers pass the
/// block with the ω column already divided by d (SingularityParams explains why).
double NormalizedConditionNumber(const Block2& m);

/// Solution (x0, x1) of m·x = (r0, r1) by Cramer's rule. Precondition: m
/// passed the singularity test (det ≠ 0); there is no check here.
struct Solution2 {
  double x0 = 0.0;
  double x1 = 0.0;
};
Solution2 SolveBlock(const Block2& m, double r0, double r1);

}  // namespace omniform::controllers
