#include "omniform/bridge/drive_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace omniform::bridge {
namespace {

// The defaults: 100 units per m/s above a 10-unit dead band, ±127; the
// default truck: wheelbase 0.33 m, max steering 30°; full scale = 30°.
config::TruckParams Truck() { return config::TruckParams{}; }

TEST(DriveCalibration, ThrottleIsDeadBandPlusSlope) {
  const DriveCalibration calibration({}, Truck());
  EXPECT_EQ(calibration.Map(0.5, 0).throttle, 60);    // 10 + 100 · 0.5
  EXPECT_EQ(calibration.Map(0.03, 0).throttle, 13);   // 10 + 3: just above min_speed 0.02
  EXPECT_EQ(calibration.Map(-0.3, 0).throttle, -40);  // reversing: −(10 + 30)
  EXPECT_FALSE(calibration.Map(0.5, 0).saturated());
}

TEST(DriveCalibration, BelowMinSpeedIsNeutral) {
  const DriveCalibration calibration({}, Truck());
  const DriveCommand command = calibration.Map(0.01, 0.0);
  EXPECT_EQ(command.throttle, 0);
  EXPECT_EQ(command.steering, 0);
  EXPECT_FALSE(command.saturated());
  // A car cannot turn on the spot: ω there is reported as clipped.
  EXPECT_TRUE(calibration.Map(0.0, 0.5).steering_saturated);
}

TEST(DriveCalibration, ThrottleSaturatesExplicitly) {
  config::DriveCalibrationConfig c;
  c.max_forward_throttle = 100;
  c.max_reverse_throttle = 0;  // no reversing
  const DriveCalibration calibration(c, Truck());
  const DriveCommand fast = calibration.Map(2.0, 0);  // 10 + 200 > 100
  EXPECT_EQ(fast.throttle, 100);
  EXPECT_TRUE(fast.throttle_saturated);
  const DriveCommand back = calibration.Map(-0.5, 0);
  EXPECT_EQ(back.throttle, 0);
  EXPECT_TRUE(back.throttle_saturated);
}

TEST(DriveCalibration, SteeringInvertsTheBicycleModel) {
  const DriveCalibration calibration({}, Truck());
  const double wheelbase = Truck().wheelbase;
  const double full_scale = Truck().max_steering_angle;
  for (double phi : {-0.4, -0.1, 0.0, 0.2, 0.5}) {
    for (double v : {0.3, 1.0, -0.4}) {
      const double omega = v * std::tan(phi) / wheelbase;  // ω = v tan φ / L
      const DriveCommand command = calibration.Map(v, omega);
      EXPECT_NEAR(command.steering_angle, phi, 1e-12) << "v " << v;
      EXPECT_EQ(command.steering, std::lround(phi / full_scale * 127)) << "phi " << phi << " v " << v;
      EXPECT_FALSE(command.steering_saturated);
    }
  }
  EXPECT_EQ(calibration.Map(0.5, 0.5 * std::tan(0.2) / wheelbase).steering, 49);  // 0.2 / 0.5236 · 127 = 48.5
}

TEST(DriveCalibration, SteeringClipsAtTheTrucksLock) {
  const DriveCalibration calibration({}, Truck());
  const DriveCommand left = calibration.Map(0.2, 3.0);  // needs φ = atan(4.95) = 78.6°
  EXPECT_EQ(left.steering, 127);
  EXPECT_NEAR(left.steering_angle, Truck().max_steering_angle, 1e-12);
  EXPECT_TRUE(left.steering_saturated);
  EXPECT_EQ(calibration.Map(0.2, -3.0).steering, -127);
}

TEST(DriveCalibration, TrimInversionAndFullScale) {
  config::DriveCalibrationConfig c;
  c.steering_trim = 5;
  c.invert_steering = true;
  c.max_steering_command = 100;
  c.full_scale_steering_angle = 0.4;
  const DriveCalibration calibration(c, Truck());
  EXPECT_EQ(calibration.Neutral().steering, 5);
  const double omega = 0.5 * std::tan(0.2) / Truck().wheelbase;
  EXPECT_EQ(calibration.Map(0.5, omega).steering, 5 - 50);  // −(0.2 / 0.4 · 100) + 5
  // φ = 0.45 rad is within the truck's lock (0.52) but past the servo's full scale: clipped at 100.
  const DriveCommand past = calibration.Map(0.5, 0.5 * std::tan(0.45) / Truck().wheelbase);
  EXPECT_EQ(past.steering, 5 - 100);
  EXPECT_TRUE(past.steering_saturated);
}

TEST(DriveCalibration, NonFiniteInputGivesNeutral) {
  const DriveCalibration calibration({}, Truck());
  const DriveCommand command = calibration.Map(std::numeric_limits<double>::quiet_NaN(), 0.1);
  EXPECT_EQ(command.throttle, 0);
  EXPECT_EQ(command.steering, 0);
  EXPECT_TRUE(command.saturated());
}

}  // namespace
}  // namespace omniform::bridge
