#include "easel/perception/paint_mapping.hpp"

#include <gtest/gtest.h>

namespace easel::perception {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_paint_set(nlohmann::json::parse(text));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(PaintSet, ParsesSrgbAndLabPaints) {
  const PaintSet s = parse_paint_set(nlohmann::json::parse(
      R"({"name": "test", "paints": [{"name": "red", "srgb": [255, 0, 0]},
                                     {"name": "grey", "lab": [50, 0, 0]}]})"));
  ASSERT_EQ(s.paints.size(), 2U);
  EXPECT_EQ(s.name, "test");
  EXPECT_NEAR(s.paints[0].lab.L, srgb_to_lab({255, 0, 0}).L, 1e-4);
  EXPECT_NEAR(s.paints[1].srgb[0], 119, 1);  // L 50 grey is about sRGB 119
}

TEST(PaintSet, RejectsMalformedSetsNamingTheField) {
  EXPECT_NE(error_of(R"({"paints": [{"name": "a", "rgb": [1, 2, 3]}]})")
                .find("paints[0]: unknown field 'rgb' (expected name, srgb or lab)"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [], "x": 1})").find("paint set: unknown field 'x'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": []})").find("paints: must be a non-empty array"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "a"}]})").find("exactly one of srgb or lab"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "a", "srgb": [1, 2, 3], "lab": [1, 2, 3]}]})")
                .find("exactly one"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "a", "srgb": [1, 2, 300]}]})").find("0..255"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "a", "srgb": [1.5, 2, 3]}]})").find("integers"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "a", "lab": [120, 0, 0]}]})").find("L must be"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"paints": [{"name": "", "lab": [20, 0, 0]}]})").find("paints[0].name"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          R"({"paints": [{"name": "a", "lab": [20, 0, 0]}, {"name": "a", "lab": [30, 0, 0]}]})")
          .find("duplicate"),
      std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("top level"), std::string::npos);
}

TEST(PaintMapping, PicksTheNearestPaintAndReportsTheResidual) {
  const PaintSet s = parse_paint_set(nlohmann::json::parse(
      R"({"paints": [{"name": "black", "srgb": [0, 0, 0]}, {"name": "white", "srgb": [255, 255, 255]},
                     {"name": "red", "srgb": [230, 20, 20]}]})"));
  std::vector<PaletteEntry> palette(2);
  palette[0].lab = srgb_to_lab({240, 240, 240});
  palette[1].lab = srgb_to_lab({200, 30, 30});
  const auto m = map_palette_to_paints(palette, s);
  ASSERT_EQ(m.size(), 2U);
  EXPECT_EQ(m[0].paint, 1U);
  EXPECT_EQ(m[1].paint, 2U);
  EXPECT_NEAR(m[1].delta_e2000, delta_e2000(palette[1].lab, s.paints[2].lab), 1e-12);
  EXPECT_GT(m[0].delta_e2000, 0.5);
  EXPECT_THROW((void)map_palette_to_paints(palette, PaintSet{}), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
