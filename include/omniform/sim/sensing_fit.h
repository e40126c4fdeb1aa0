#pragma once
// The geometric sensor's noise model measured on rendered runs
// (tools/formation_sensing_fit, DESIGN.md "Geometric sensing").
//
// Samples: for every teammate detection of an accepted rendered frame, its
// errors against the truth (bearing wrapped to (−π, π], range) at the true
// range; for every teammate the truth puts in view of an accepted frame,
// whether it was detected; for every obstacle reading valid in both, the
// distance's error. The fit:
// - per range bin (bin_width wide), a robust σ of each error: 1.4826 × the
//   median absolute deviation from the bin's median — a detection
//   associated with the wrong blob, or an obstacle the rendered detector
//   remembered out of view, would dominate an RMS; the medians are the
//   biases, reported and not modelled (the rendered pipeline is calibrated
//   to none);
// - σ_β(ρ) = b0 + b1 ρ and σ_ρ(ρ) = r0 + r2 ρ² by least squares over the
//   bins' σs weighted by their sample counts (a bin of fewer than
//   min_bin_samples is left out); a coefficient the fit makes negative is
//   set to 0 and the other refitted alone;
// - max_range: the truth's view is taken out to far beyond the camera's
//   reach; the lower edge of the first bin (of min_bin_samples or more) in
//   which fewer than half of the teammates in view were detected, or, when
//   there is none, the start model's value or the farthest detection if
//   farther (the data cannot say more);
// - detection_probability = detected / in view within max_range;
//   obstacle_sigma the robust σ of all obstacle errors.
// What has no samples keeps the value it had (the `start` model).
#include <string>
#include <utility>
#include <vector>

#include "omniform/config/world_config.h"

namespace omniform::sim {

struct SensingFitBin {
  double range = 0.0;  ///< [m] centre of the bin
  int samples = 0;
  double bearing_sigma = 0.0, range_sigma = 0.0;  ///< [rad], [m] robust σ
  double bearing_bias = 0.0, range_bias = 0.0;    ///< [rad], [m] medians
};

struct SensingFit {
  config::GeometricSensingParams params;  ///< the fitted model
  std::vector<SensingFitBin> bins;        ///< the bins used
  int detections = 0;                     ///< detection samples
  int in_view = 0, detected = 0;          ///< teammates in view of accepted frames, and of them detected
  int obstacle_samples = 0;
  double obstacle_bias = 0.0;             ///< [m] median of the obstacle distance errors
  double max_detected_range = 0.0;        ///< [m] the farthest true range of a detection
};

class SensingFitter {
 public:
  explicit SensingFitter(double bin_width = 0.25, int min_bin_samples = 20);
  void AddDetection(double true_range, double bearing_error, double range_error);
  void AddInView(double true_range, bool detected);
  void AddObstacle(double distance_error);
  SensingFit Fit(const config::GeometricSensingParams& start) const;

 private:
  struct Sample {
    double range, bearing_error, range_error;
  };
  double bin_width_;
  int min_bin_samples_;
  std::vector<Sample> detections_;
  std::vector<std::pair<double, bool>> in_view_;  // true range, detected
  std::vector<double> obstacle_errors_;
};

/// `text` (a scenario file) with `sensing: geometric:` set to the fitted
/// keys of `params` — one flow-map line under `sensing:`, replacing a
/// `geometric:` entry there (a one-line one, or a block one with its
/// indented lines) or added; `sensing:` itself added at the end when absent.
/// Every other line is kept as it was. Throws std::invalid_argument when
/// `sensing` is written inline (`sensing: {...}`).
std::string WriteGeometricSensing(const std::string& text, const config::GeometricSensingParams& params);

}  // namespace omniform::sim
