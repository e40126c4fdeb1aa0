#pragma once
// A Schmitt trigger: a two-threshold switch so that noise on a signal near one
// threshold cannot make a mode switch chatter (DESIGN.md, "Hybrid modes").
// Example, obstacle avoidance of §IV-A: SDoC when δ < δ_safe, SBC when
// δ > δ_safe becomes Hysteresis(δ_safe - m, δ_safe + m, kOnBelowLow).
// Units are those of the signal (metres for δ, radians for angles).

namespace omniform::hybrid {

/// Which side of the band turns the trigger on.
enum class HysteresisSense {
  kOnBelowLow,   ///< On when x < low, off when x > high.
  kOnAboveHigh,  ///< On when x > high, off when x < low.
};

class Hysteresis {
 public:
  /// Throws std::invalid_argument unless low and high are finite and low < high.
  Hysteresis(double low, double high, HysteresisSense sense, bool initially_on = false);

  /// Feeds one sample and returns the new state. Inside [low, high] the state
  /// is kept; a NaN sample is ignored (keeps the state).
  bool Update(double x);
  bool IsOn() const { return on_; }
  /// Forces the state, e.g. when the mode it guards is entered by another route.
  void Reset(bool on) { on_ = on; }
  double low() const { return low_; }
  double high() const { return high_; }

 private:
  double low_;
  double high_;
  HysteresisSense sense_;
  bool on_;
};

}  // namespace omniform::hybrid
