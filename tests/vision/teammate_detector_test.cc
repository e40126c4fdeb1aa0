#include "omniform/vision/teammate_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "vision_test_util.h"

namespace omniform::vision {
namespace {

using ::testing::HasSubstr;
using testing::kPi;

constexpr int kWidth = 640, kHeight = 480;

struct Placed {
  int color;
  double x, y;  // [m] collar axis in the observer's body frame
};

std::vector<Teammate> EightTeammates(const config::CollarParams& collar = {}) {
  std::vector<Teammate> teammates;
  const auto colors = config::DefaultColors();
  for (int c = 0; c < 8; ++c) teammates.push_back({c + 2, colors[static_cast<std::size_t>(c)].name, collar, {}});
  return teammates;
}

// Eight collars at bearings 45° apart (jittered) and ranges in [min, max]:
// they never overlap in the image.
std::vector<Placed> RandomScene(std::mt19937& rng, double min_range, double max_range) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), range(min_range, max_range);
  std::vector<int> order{0, 1, 2, 3, 4, 5, 6, 7};
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Placed> scene;
  for (int k = 0; k < 8; ++k) {
    const double bearing = (k - 3.5) * kPi / 4.0 + jitter(rng), r = range(rng);
    scene.push_back({order[static_cast<std::size_t>(k)], r * std::cos(bearing), r * std::sin(bearing)});
  }
  return scene;
}

std::vector<std::uint8_t> Render(const std::vector<Placed>& scene, const config::CameraParams& camera,
                                 const config::CollarParams& collar, std::uint32_t seed) {
  cv::Mat yuv = testing::TexturedFloor(kWidth, kHeight, seed);
  const auto colors = config::DefaultColors();
  for (const Placed& p : scene) {
    testing::DrawCollar(yuv, camera, collar, collar.band_height, p.x, p.y,
                        testing::Paint(colors[static_cast<std::size_t>(p.color)]));
  }
  return testing::PackYuyv(yuv);
}

struct Errors {
  double bearing_rms_deg = 0, range_rms_pct = 0, naive_range_rms_pct = 0;
  int detections = 0, missed = 0;
};

Errors Measure(const config::CameraParams& camera, const config::CollarParams& collar, double min_range,
               double max_range, int frames) {
  std::mt19937 rng(42);
  TeammateDetector detector(camera, config::DefaultColors(), EightTeammates(collar));
  const CollarFootprintModel model(camera, collar);
  Errors errors;
  double bearing_sq = 0, range_sq = 0, naive_sq = 0;
  for (int frame = 0; frame < frames; ++frame) {
    const auto scene = RandomScene(rng, min_range, max_range);
    const auto bytes = Render(scene, camera, collar, static_cast<std::uint32_t>(frame));
    std::vector<Detection> detections;
    EXPECT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
    for (const Placed& p : scene) {
      const auto found = std::find_if(detections.begin(), detections.end(),
                                      [&](const Detection& d) { return d.color == p.color; });
      if (found == detections.end()) {
        ++errors.missed;
        continue;
      }
      EXPECT_EQ(found->teammate, p.color + 2);
      const double range = std::hypot(p.x, p.y);
      const double bearing_error = std::remainder(found->bearing - std::atan2(p.y, p.x), 2 * kPi);
      bearing_sq += bearing_error * bearing_error;
      range_sq += std::pow((found->range - range) / range, 2);
      const auto ray = detector.Camera().Lift({found->centroid_u, found->centroid_v});
      naive_sq += std::pow((*model.FlatFloorRange(*ray) - range) / range, 2);
      ++errors.detections;
    }
  }
  const double n = std::max(1, errors.detections);
  errors.bearing_rms_deg = std::sqrt(bearing_sq / n) * 180.0 / kPi;
  errors.range_rms_pct = 100.0 * std::sqrt(range_sq / n);
  errors.naive_range_rms_pct = 100.0 * std::sqrt(naive_sq / n);
  return errors;
}

// The accuracy bound on clean frames drawn with cv::omnidir's forward
// model: bearing ≤ 0.5° RMS, range ≤ 3 % RMS within 2 m, all 8 colours found.
TEST(TeammateDetector, BearingAndRangeOfEightTeammatesWithinTwoMetres) {
  const Errors errors = Measure(config::CameraParams{}, config::CollarParams{}, 0.5, 2.0, 12);
  EXPECT_EQ(errors.missed, 0) << "all 8 colours at once";
  EXPECT_EQ(errors.detections, 8 * 12);
  EXPECT_LE(errors.bearing_rms_deg, 0.5);
  EXPECT_LE(errors.range_rms_pct, 3.0);
  std::printf("[ figures  ] bearing %.3f deg RMS, range %.2f %% RMS (flat-floor ray alone: %.2f %%), %d detections\n",
              errors.bearing_rms_deg, errors.range_rms_pct, errors.naive_range_rms_pct, errors.detections);
}

TEST(TeammateDetector, SameBoundsWithADistortedCalibration) {
  config::CameraParams camera;
  camera.xi = 0.95;
  camera.fx = 185.0;
  camera.fy = 182.0;
  camera.cx = 318.4;
  camera.cy = 243.1;
  camera.skew = 0.5;
  camera.distortion = {-0.05, 0.01, 0.001, -0.0008};
  const Errors errors = Measure(camera, config::CollarParams{}, 0.5, 2.0, 6);
  EXPECT_EQ(errors.missed, 0);
  EXPECT_LE(errors.bearing_rms_deg, 0.5);
  EXPECT_LE(errors.range_rms_pct, 3.0);
  std::printf("[ figures  ] distorted: bearing %.3f deg RMS, range %.2f %% RMS\n", errors.bearing_rms_deg,
              errors.range_rms_pct);
}

TEST(TeammateDetector, CollarAboveTheViewpointGivesRangeToo) {
  config::CollarParams collar;
  // 0.15 m above the 0.40 m viewpoint: blobs outside the horizon circle;
  // from 1 m out they lie inside the 640 x 480 frame (nearer ones are cut
  // by its top and bottom edges and refused).
  collar.height = 0.55;
  const Errors errors = Measure(config::CameraParams{}, collar, 1.0, 2.0, 4);
  EXPECT_EQ(errors.missed, 0);
  EXPECT_LE(errors.bearing_rms_deg, 0.5);
  EXPECT_LE(errors.range_rms_pct, 3.0);
}

TEST(TeammateDetector, SigmasAreThePixelNoisePropagatedThroughTheGeometry) {
  // Monte Carlo: jitter the centroid by the assumed pixel noise; the spread
  // of (β, ρ) must match the reported sigmas. 4000 samples: the sample
  // standard deviation is within ±3.4 % at 3σ, so allow 8 %.
  TeammateDetectorParams params;
  params.centroid_sigma_px = 0.7;
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates(), params);
  const std::vector<Placed> scene{{3, 1.2, 0.9}};
  const auto bytes = Render(scene, config::CameraParams{}, config::CollarParams{}, 9);
  std::vector<Detection> detections;
  ASSERT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
  ASSERT_EQ(detections.size(), 1u);
  const Detection& d = detections[0];
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, params.centroid_sigma_px);
  double sum_b = 0, sum_bb = 0, sum_r = 0, sum_rr = 0;
  constexpr int kSamples = 4000;
  for (int i = 0; i < kSamples; ++i) {
    const auto br = detector.BearingAndRange({d.centroid_u + noise(rng), d.centroid_v + noise(rng)}, d.color);
    ASSERT_TRUE(br.has_value());
    sum_b += (*br)[0];
    sum_bb += (*br)[0] * (*br)[0];
    sum_r += (*br)[1];
    sum_rr += (*br)[1] * (*br)[1];
  }
  const double sigma_b = std::sqrt(sum_bb / kSamples - std::pow(sum_b / kSamples, 2));
  const double sigma_r = std::sqrt(sum_rr / kSamples - std::pow(sum_r / kSamples, 2));
  EXPECT_NEAR(d.bearing_sigma / sigma_b, 1.0, 0.08);
  EXPECT_NEAR(d.range_sigma / sigma_r, 1.0, 0.08);
  EXPECT_GT(d.range_sigma, 0.0);
  std::printf("[ figures  ] at 1.5 m: bearing sigma %.4f deg, range sigma %.4f m (Monte Carlo %.4f deg, %.4f m)\n",
              d.bearing_sigma * 180 / kPi, d.range_sigma, sigma_b * 180 / kPi, sigma_r);
}

TEST(TeammateDetector, RangeSigmaGrowsTowardsTheHorizon) {
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates());
  const auto near = Render({{0, 0.6, 0.0}}, config::CameraParams{}, config::CollarParams{}, 1);
  const auto far = Render({{0, 2.0, 0.0}}, config::CameraParams{}, config::CollarParams{}, 1);
  std::vector<Detection> a, b;
  detector.Detect(testing::View(near, kWidth, kHeight), &a);
  detector.Detect(testing::View(far, kWidth, kHeight), &b);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_GT(b[0].range_sigma, 4.0 * a[0].range_sigma);
}

TEST(TeammateDetector, ShapeCheckRejectsBlobsThatAreNoCollar) {
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates());
  const auto colors = config::DefaultColors();
  cv::Mat yuv = testing::TexturedFloor(kWidth, kHeight, 4);
  // Where a collar at about 1 m would be: a 40 x 40 square (area ×~8), a long
  // thin radial bar (spread along the radius ×~3) and speckles under min_area.
  cv::rectangle(yuv, cv::Rect(470, 220, 40, 40), testing::Paint(colors[0]), cv::FILLED);
  cv::rectangle(yuv, cv::Rect(300, 60, 4, 60), testing::Paint(colors[1]), cv::FILLED);
  cv::rectangle(yuv, cv::Rect(150, 240, 2, 3), testing::Paint(colors[2]), cv::FILLED);
  // And a real collar, which stays.
  testing::DrawCollar(yuv, config::CameraParams{}, config::CollarParams{}, 0.10, -1.0, -0.5, testing::Paint(colors[3]));
  const auto bytes = testing::PackYuyv(yuv);
  std::vector<Detection> detections;
  ASSERT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].color, 3);
  EXPECT_GT(detections[0].quality, 0.5);
  EXPECT_EQ(detector.LastRejectedBlobs(), 2) << "square and bar refused; the speckle never became a blob";
}

TEST(TeammateDetector, ExpectedFootprintMatchesTheDrawnCollars) {
  // The shape-check hook against what the forward model draws: area within
  // 15 % for collars 0.5–2 m out, 25 % at 3 m (the drawn blobs lose about a
  // pixel at each run end to chroma averaging and gain about half a pixel
  // all round to the fill's edge rule: a perimeter effect, larger for the
  // smaller far blobs).
  // Segmented with the configured boxes themselves (no desaturation
  // tolerance, which also takes in the pairs half collar, half floor).
  const CollarFootprintModel model(config::CameraParams{}, config::CollarParams{});
  TeammateDetectorParams exact;
  exact.desaturation_tolerance = 0;
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates(), exact);
  for (double range : {0.5, 0.8, 1.2, 2.0, 3.0}) {
    for (double bearing : {0.3, 2.0, -2.6}) {
      const auto bytes = Render({{5, range * std::cos(bearing), range * std::sin(bearing)}}, config::CameraParams{},
                                config::CollarParams{}, 2);
      std::vector<Detection> detections;
      detector.Detect(testing::View(bytes, kWidth, kHeight), &detections);
      ASSERT_EQ(detections.size(), 1u) << range << " m";
      const auto expected = model.AtPixel({detections[0].centroid_u, detections[0].centroid_v});
      ASSERT_TRUE(expected.has_value());
      EXPECT_NEAR(detections[0].area / expected->area_px, 1.0, range > 2.0 ? 0.25 : 0.15) << range << " m, bearing " << bearing;
    }
  }
}

TEST(TeammateDetector, MalformedFramesAndUniformFramesGiveNoDetection) {
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates());
  std::vector<Detection> detections{Detection{}};
  std::vector<std::uint8_t> bytes(kWidth * kHeight * 2, 128);
  EXPECT_EQ(detector.Detect({bytes.data(), bytes.size() - 2, kWidth, kHeight, PixelFormat::kYuyv}, &detections),
            ImageStatus::kBufferTooShort);
  EXPECT_TRUE(detections.empty());
  EXPECT_EQ(detector.Detect({bytes.data(), bytes.size(), kWidth - 1, kHeight, PixelFormat::kYuyv}, &detections),
            ImageStatus::kOddWidth);
  EXPECT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
  EXPECT_TRUE(detections.empty()) << "empty grey frame";
  cv::Mat red(kHeight, kWidth, CV_8UC3, testing::Paint(config::DefaultColors()[0]));
  bytes = testing::PackYuyv(red);
  EXPECT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
  EXPECT_TRUE(detections.empty()) << "a frame all red is no collar";
  EXPECT_EQ(detector.LastRejectedBlobs(), 1);
}

TEST(TeammateDetector, BlobsCutByTheImageBorderAreRefused) {
  // A collar half outside the frame has a biased centroid: not reported.
  TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), EightTeammates());
  cv::Mat yuv = testing::TexturedFloor(kWidth, kHeight, 6);
  testing::DrawCollar(yuv, config::CameraParams{}, config::CollarParams{}, 0.10, 0.0, 1.5,
                      testing::Paint(config::DefaultColors()[4]));
  cv::Mat cut = yuv(cv::Rect(0, 20, kWidth, kHeight - 20)).clone();  // drop the top 20 rows
  const auto whole = testing::PackYuyv(yuv);
  const auto bytes = testing::PackYuyv(cut);
  std::vector<Detection> detections;
  detector.Detect(testing::View(whole, kWidth, kHeight), &detections);
  EXPECT_EQ(detections.size(), 1u);
  detector.Detect(testing::View(bytes, kWidth, kHeight - 20), &detections);
  EXPECT_TRUE(detections.empty());
  EXPECT_EQ(detector.LastRejectedBlobs(), 1);
}

// The JPEG tolerance widens each U/V interval toward grey only: blue's U
// [178, 218] to [170, 218], yellow's U [38, 78] to [38, 86], a V interval
// round grey untouched; never past grey; and the default palette's boxes
// stay disjoint (their gaps are 9-10), so no pixel is two teammates' colour.
// Two collars of one teammate's colour in one frame (a misread band, a
// collar cut in two, a look-alike): both are reported, the better first, so
// that a leader's observer can take the one its track explains rather than
// whichever shape scores higher (leader_observer.h).
TEST(TeammateDetector, EveryCandidateOfAnIdentityIsReportedBestFirst) {
  const config::CameraParams camera;
  const config::CollarParams collar;
  TeammateDetector detector(camera, config::DefaultColors(), EightTeammates(collar));
  const std::vector<Placed> scene{{3, 1.2, 0.4}, {3, -0.9, -1.3}, {5, 0.3, 1.5}};
  const auto bytes = Render(scene, camera, collar, 7);
  std::vector<Detection> detections;
  ASSERT_EQ(detector.Detect(testing::View(bytes, kWidth, kHeight), &detections), ImageStatus::kOk);
  std::vector<Detection> of_three;
  for (const Detection& d : detections) {
    if (d.color == 3) of_three.push_back(d);
  }
  ASSERT_EQ(of_three.size(), 2u);
  EXPECT_EQ(of_three[0].teammate, 5);
  EXPECT_EQ(of_three[1].teammate, 5);
  EXPECT_GE(of_three[0].quality, of_three[1].quality);
  for (const Placed& p : {scene[0], scene[1]}) {
    const double range = std::hypot(p.x, p.y);
    const bool found = std::any_of(of_three.begin(), of_three.end(), [&](const Detection& d) {
      return std::abs(std::remainder(d.bearing - std::atan2(p.y, p.x), 2 * kPi)) < 0.02 &&
             std::abs(d.range - range) < 0.05 * range;
    });
    EXPECT_TRUE(found) << "the collar at (" << p.x << ", " << p.y << ")";
  }
  EXPECT_EQ(std::count_if(detections.begin(), detections.end(), [](const Detection& d) { return d.color == 5; }), 1);
}

TEST(TeammateDetector, DesaturationToleranceWidensTowardGreyOnly) {
  const std::vector<config::ColorConfig> palette = config::DefaultColors();
  const std::vector<config::ColorConfig> widened = WidenTowardGrey(palette, 8);
  ASSERT_EQ(widened.size(), palette.size());
  const auto find = [&widened](const std::string& name) {
    for (const config::ColorConfig& c : widened) {
      if (c.name == name) return c;
    }
    return config::ColorConfig{};
  };
  EXPECT_EQ(find("blue").u, (std::array<int, 2>{170, 218}));
  EXPECT_EQ(find("blue").v, (std::array<int, 2>{108, 148}));
  EXPECT_EQ(find("yellow").u, (std::array<int, 2>{38, 86}));
  EXPECT_EQ(find("violet").v, (std::array<int, 2>{149, 197}));
  EXPECT_EQ(find("blue").y, (std::array<int, 2>{40, 220}));
  EXPECT_EQ(WidenTowardGrey(palette, 60)[2].u[0], 128) << "not past grey";
  for (std::size_t a = 0; a < widened.size(); ++a) {
    for (std::size_t b = a + 1; b < widened.size(); ++b) {
      const auto overlap = [](const std::array<int, 2>& p, const std::array<int, 2>& q) {
        return p[0] <= q[1] && q[0] <= p[1];
      };
      EXPECT_FALSE(overlap(widened[a].u, widened[b].u) && overlap(widened[a].v, widened[b].v))
          << widened[a].name << " and " << widened[b].name;
    }
  }
  TeammateDetectorParams bad;
  bad.desaturation_tolerance = -1;
  EXPECT_THROW({ TeammateDetector d(config::CameraParams{}, palette, EightTeammates(), bad); }, std::invalid_argument);
}

TEST(TeammateDetector, RejectsUnknownAndSharedColours) {
  auto teammates = EightTeammates();
  teammates[3].color = "magenta";
  try {
    TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), teammates);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("robot 5's colour 'magenta' is not in the palette"));
  }
  teammates = EightTeammates();
  teammates[3].color = teammates[2].color;
  try {
    TeammateDetector detector(config::CameraParams{}, config::DefaultColors(), teammates);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("robots 4 and 5 both wear 'blue'"));
  }
  config::CollarParams level;
  level.height = 0.405;
  try {
    CollarFootprintModel model(config::CameraParams{}, level);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("level rays give no range"));
  }
}

TEST(CollarFootprintModel, FlatFloorRangeIsTheRaysHitOnTheCollarPlane) {
  const CollarFootprintModel model(config::CameraParams{}, config::CollarParams{});
  const Eigen::Vector3d toward(1.3, -0.4, 0.2 - 0.4);
  EXPECT_NEAR(*model.FlatFloorRange(toward.normalized()), std::hypot(1.3, 0.4), 1e-12);
  EXPECT_FALSE(model.FlatFloorRange(Eigen::Vector3d(1, 0, 0.1).normalized()).has_value()) << "ray goes up";
  EXPECT_FALSE(model.RangeFromRay(Eigen::Vector3d(1, 0, -1).normalized()).has_value()) << "under min_range";
  EXPECT_FALSE(model.AtRange(50.0).has_value());
}

}  // namespace
}  // namespace omniform::vision
