#include "omniform/vision/yuv_lut_segmenter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "vision_test_util.h"

namespace omniform::vision {
namespace {

using ::testing::HasSubstr;

bool InBox(const config::ColorConfig& c, int y, int u, int v) {
  return y >= c.y[0] && y <= c.y[1] && u >= c.u[0] && u <= c.u[1] && v >= c.v[0] && v <= c.v[1];
}

// Eight colours whose boxes overlap (a pixel may carry several bits).
std::vector<config::ColorConfig> OverlappingColors(std::mt19937& rng) {
  std::vector<config::ColorConfig> colors;
  std::uniform_int_distribution<int> corner(0, 255);
  for (int c = 0; c < 8; ++c) {
    config::ColorConfig color;
    color.name = "c" + std::to_string(c);
    for (auto* interval : {&color.y, &color.u, &color.v}) {
      int a = corner(rng), b = corner(rng);
      *interval = {std::min(a, b), std::max(a, b)};
    }
    colors.push_back(color);
  }
  return colors;
}

TEST(YuvLutSegmenter, ClassMaskIsTheSetOfBoxesThatContainThePixel) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const auto colors = OverlappingColors(rng);
    const YuvLutSegmenter segmenter(colors);
    std::uniform_int_distribution<int> value(0, 255);
    for (int i = 0; i < 20000; ++i) {
      const int y = value(rng), u = value(rng), v = value(rng);
      unsigned expected = 0;
      for (int c = 0; c < 8; ++c) expected |= InBox(colors[static_cast<std::size_t>(c)], y, u, v) ? 1u << c : 0u;
      ASSERT_EQ(segmenter.ClassOf(static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v)),
                expected);
    }
  }
}

TEST(YuvLutSegmenter, BothPixelsOfAPairUseThePairsChromaAndTheirOwnLuma) {
  std::mt19937 rng(11);
  const auto colors = OverlappingColors(rng);
  const YuvLutSegmenter segmenter(colors);
  std::uniform_int_distribution<int> value(0, 255);
  // Every width from 0 to 40 exercises the 8-pixel body and the pair tail.
  for (int width = 0; width <= 40; width += 2) {
    std::vector<std::uint8_t> row(static_cast<std::size_t>(2 * width));
    for (auto& byte : row) byte = static_cast<std::uint8_t>(value(rng));
    std::vector<std::uint8_t> classes(static_cast<std::size_t>(width) + 1, 0xAB);
    segmenter.ClassifyRow(row.data(), width, classes.data());
    for (int x = 0; x < width; ++x) {
      const std::size_t pair = static_cast<std::size_t>(x / 2) * 4;
      EXPECT_EQ(classes[static_cast<std::size_t>(x)],
                segmenter.ClassOf(row[pair + static_cast<std::size_t>(2 * (x % 2))], row[pair + 1], row[pair + 3]))
          << "width " << width << " x " << x;
    }
    EXPECT_EQ(classes[static_cast<std::size_t>(width)], 0xAB) << "wrote past the row";
  }
}

TEST(YuvLutSegmenter, DefaultPaletteSegmentsEachPaintAsItsOwnColourOnly) {
  const auto colors = config::DefaultColors();
  const YuvLutSegmenter segmenter(colors);
  ASSERT_EQ(segmenter.NumColors(), 8);
  for (int c = 0; c < 8; ++c) {
    const auto& paint = colors[static_cast<std::size_t>(c)].yuv;
    EXPECT_EQ(segmenter.ClassOf(static_cast<std::uint8_t>(paint[0]), static_cast<std::uint8_t>(paint[1]),
                                static_cast<std::uint8_t>(paint[2])),
              1u << c)
        << colors[static_cast<std::size_t>(c)].name;
    EXPECT_EQ(segmenter.ColorIndex(colors[static_cast<std::size_t>(c)].name), c);
  }
  EXPECT_EQ(segmenter.ClassOf(128, 128, 128), 0) << "grey is no colour";
  EXPECT_EQ(segmenter.ColorIndex("magenta"), -1);
}

// ClassifyRow passes 16 pixels whose chroma lies in the background box
// without a look-up: on rows of the camera's width mixing such pixels with
// coloured ones and with chroma just outside the box, it must give each
// pixel the class of its own Y and its pair's chroma, and say whether any
// pixel has one.
TEST(YuvLutSegmenter, ClassifyRowGivesEachPixelItsBoxesOnWideRows) {
  std::mt19937 rng(7);
  const std::vector<config::ColorConfig> colors = config::DefaultColors();
  const YuvLutSegmenter segmenter(colors);
  ASSERT_TRUE(segmenter.BackgroundChroma().has_value());
  const YuvLutSegmenter::ChromaBox box = *segmenter.BackgroundChroma();
  EXPECT_LE(box.u_min, 128);
  EXPECT_GE(box.u_max, 128);
  EXPECT_LE(box.v_min, 128);
  EXPECT_GE(box.v_max, 128);
  for (int u = box.u_min; u <= box.u_max; ++u) {
    for (int v = box.v_min; v <= box.v_max; ++v) {
      for (int y = 0; y < 256; y += 15) {
        ASSERT_EQ(segmenter.ClassOf(static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(u),
                                    static_cast<std::uint8_t>(v)),
                  0)
            << "the background box holds a colour at " << u << ", " << v;
      }
    }
  }
  const int width = 640;
  std::uniform_int_distribution<int> byte(0, 255), kind(0, 9), edge(0, 3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> row(2 * width), classes(width);
    const bool background_only = trial % 4 == 0;
    for (int pair = 0; pair < width / 2; ++pair) {
      std::uint8_t* p = row.data() + 4 * pair;
      p[0] = static_cast<std::uint8_t>(byte(rng));
      p[2] = static_cast<std::uint8_t>(byte(rng));
      const int k = background_only ? 0 : kind(rng);
      if (k < 6) {  // inside the box, at its edges too
        p[1] = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(box.u_min, box.u_max)(rng));
        p[3] = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(box.v_min, box.v_max)(rng));
      } else if (k < 8) {  // just outside one side
        const int side = edge(rng);
        p[1] = static_cast<std::uint8_t>(side == 0 ? std::max(0, box.u_min - 1)
                                                   : (side == 1 ? std::min(255, box.u_max + 1) : 128));
        p[3] = static_cast<std::uint8_t>(side == 2 ? std::max(0, box.v_min - 1)
                                                   : (side == 3 ? std::min(255, box.v_max + 1) : 128));
      } else {  // anywhere
        p[1] = static_cast<std::uint8_t>(byte(rng));
        p[3] = static_cast<std::uint8_t>(byte(rng));
      }
    }
    const bool any = segmenter.ClassifyRow(row.data(), width, classes.data());
    bool expected_any = false;
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* pair = row.data() + 4 * (x / 2);
      const std::uint8_t expected = segmenter.ClassOf(pair[(x % 2) * 2], pair[1], pair[3]);
      ASSERT_EQ(classes[static_cast<std::size_t>(x)], expected) << "trial " << trial << ", pixel " << x;
      expected_any = expected_any || expected != 0;
    }
    EXPECT_EQ(any, expected_any) << "trial " << trial;
    if (background_only) {
      EXPECT_FALSE(any);
    }
  }
}

TEST(YuvLutSegmenter, NoBackgroundBoxWhenAColourHoldsGrey) {
  config::ColorConfig grey;
  grey.name = "grey";
  grey.y = {0, 255};
  grey.u = {120, 136};
  grey.v = {120, 136};
  EXPECT_FALSE(YuvLutSegmenter({grey}).BackgroundChroma().has_value());
  std::vector<std::uint8_t> row(2 * 64, 128), classes(64);
  EXPECT_TRUE(YuvLutSegmenter({grey}).ClassifyRow(row.data(), 64, classes.data()));
  EXPECT_EQ(classes, std::vector<std::uint8_t>(64, 1));
}

TEST(YuvLutSegmenter, RejectsMoreThanEightColoursAndBadIntervalsByName) {
  auto colors = config::DefaultColors();
  colors.push_back(colors.front());
  colors.back().name = "ninth";
  try {
    YuvLutSegmenter segmenter(colors);
    FAIL() << "nine colours accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("9 colours given, at most 8"));
  }
  colors = config::DefaultColors();
  colors[2].u = {200, 100};
  try {
    YuvLutSegmenter segmenter(colors);
    FAIL() << "min > max accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("colour 'blue': u interval [200, 100]"));
  }
  colors[2].u = {0, 256};
  EXPECT_THROW(YuvLutSegmenter{colors}, std::invalid_argument);
}

TEST(YuvLutSegmenter, ClassifyReportsAMalformedFrameAndLeavesNoClasses) {
  const YuvLutSegmenter segmenter(config::DefaultColors());
  std::vector<std::uint8_t> bytes(64 * 8 * 2, 128);
  std::vector<std::uint8_t> classes(5, 1);
  EXPECT_EQ(segmenter.Classify({bytes.data(), bytes.size() - 1, 64, 8, PixelFormat::kYuyv}, &classes),
            ImageStatus::kBufferTooShort);
  EXPECT_TRUE(classes.empty());
  EXPECT_EQ(segmenter.Classify({bytes.data(), bytes.size(), 63, 8, PixelFormat::kYuyv}, &classes), ImageStatus::kOddWidth);
  EXPECT_EQ(segmenter.Classify({bytes.data(), bytes.size(), 64, 8, PixelFormat::kBgr}, &classes), ImageStatus::kWrongFormat);
  EXPECT_EQ(segmenter.Classify({nullptr, 0, 64, 8, PixelFormat::kYuyv}, &classes), ImageStatus::kEmpty);
  EXPECT_EQ(segmenter.Classify({bytes.data(), bytes.size(), 64, 8, PixelFormat::kYuyv}, &classes), ImageStatus::kOk);
  EXPECT_EQ(classes.size(), 64u * 8u);
}

}  // namespace
}  // namespace omniform::vision
