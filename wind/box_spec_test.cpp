// check_box_spec() (wind/box.hpp): every bad field is refused with a message that names it, by
// check_box_spec() and by generate_box() alike; the edges of the valid range are accepted.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_test_support.hpp"

namespace windlog::wind {
namespace {

using testing::iec_box_spec;

BoxLowBand low_band(double cutoff_hz, std::size_t i1, std::size_t i2) {
  BoxLowBand b;
  b.cutoff_hz = cutoff_hz;
  b.index1 = i1;
  b.index2 = i2;
  return b;
}

struct BadSpec {
  const char* what;
  std::function<void(BoxSpec&)> edit;
  SynthesisErrc code;
  const char* message;  // a substring of the error message
};

TEST(BoxSpecCheck, RejectsEachBadFieldNamingIt) {
  const BadSpec cases[] = {
      {"one point", [](BoxSpec& s) { s.n1 = s.n2 = 1; }, SynthesisErrc::kInvalidLength,
       "at least 2 points (got 1x1)"},
      {"odd nt", [](BoxSpec& s) { s.nt = 1023; }, SynthesisErrc::kInvalidLength,
       "even number of time steps >= 4 (got 1023)"},
      {"nt 2", [](BoxSpec& s) { s.nt = 2; }, SynthesisErrc::kInvalidLength, "(got 2)"},
      {"dt 0", [](BoxSpec& s) { s.dt_s = 0.0; }, SynthesisErrc::kInvalidTimeStep, "dt must be > 0"},
      {"dt NaN", [](BoxSpec& s) { s.dt_s = std::nan(""); }, SynthesisErrc::kInvalidTimeStep,
       "dt must be > 0"},
      {"negative d1", [](BoxSpec& s) { s.d1_m = -5.0; }, SynthesisErrc::kInvalidLength,
       "spacings must be > 0"},
      {"zero d2", [](BoxSpec& s) { s.d2_m = 0.0; }, SynthesisErrc::kInvalidLength,
       "spacings must be > 0"},
      {"z_bottom 0", [](BoxSpec& s) { s.z_bottom_m = 0.0; }, SynthesisErrc::kInvalidModel,
       "bottom row must be above the ground"},
      {"z_bottom < 0", [](BoxSpec& s) { s.z_bottom_m = -3.0; }, SynthesisErrc::kInvalidModel,
       "z_bottom -3"},
      {"hub speed 0", [](BoxSpec& s) { s.hub_speed_ms = 0.0; }, SynthesisErrc::kInvalidModel,
       "hub speed must be > 0"},
      {"texture, odd n1", [](BoxSpec& s) { s.plane = BoxPlane::kHorizontal, s.n1 = 7; },
       SynthesisErrc::kInvalidLength, "even number of points (y has 7)"},
      {"texture, odd n2", [](BoxSpec& s) { s.plane = BoxPlane::kHorizontal, s.n2 = 9; },
       SynthesisErrc::kInvalidLength, "even number of points (x has 9)"},
      {"periodic y, odd n1", [](BoxSpec& s) { s.periodic_y = true, s.n1 = 5; },
       SynthesisErrc::kInvalidLength, "(y has 5)"},
      {"1 component", [](BoxSpec& s) { s.components = 1; }, SynthesisErrc::kInvalidModel,
       "2 or 3 components"},
      {"no w psd", [](BoxSpec& s) { s.psd[2] = {}; }, SynthesisErrc::kInvalidModel, "no spectrum"},
      {"negative decay", [](BoxSpec& s) { s.coherence[1].decay_v = -1.0; },
       SynthesisErrc::kInvalidModel, "coherence decay"},
      {"log profile, z0 0",
       [](BoxSpec& s) { s.profile = BoxProfile::kLog, s.profile_roughness_m = 0.0; },
       SynthesisErrc::kInvalidModel, "z0 > 0"},
      {"low band off the grid", [](BoxSpec& s) { s.low_band = low_band(0.1, s.n1, 0); },
       SynthesisErrc::kInvalidLength, "constrained point is off the grid"},
      {"low band off the grid in z", [](BoxSpec& s) { s.low_band = low_band(0.1, 0, s.n2); },
       SynthesisErrc::kInvalidLength, "off the grid"},
      {"cut-off 0", [](BoxSpec& s) { s.low_band = low_band(0.0, 1, 1); },
       SynthesisErrc::kInvalidCutoff, "cut-off must be > 0"},
  };
  BoxSpec good = iec_box_spec(4, 4, 5.0, 5.0, 64, 0.25, CoherenceKind::kIec);
  ASSERT_TRUE(check_box_spec(good));
  for (const BadSpec& c : cases) {
    BoxSpec s = good;
    c.edit(s);
    const auto checked = check_box_spec(s);
    ASSERT_FALSE(checked) << c.what;
    EXPECT_EQ(checked.error().code, c.code) << c.what;
    EXPECT_NE(checked.error().message.find(c.message), std::string::npos)
        << c.what << ": " << checked.error().message;
    const auto box = generate_box(s, 1);  // generate_box refuses it the same way
    ASSERT_FALSE(box) << c.what;
    EXPECT_EQ(box.error().message, checked.error().message);
  }
}

TEST(BoxSpecCheck, AcceptsTheEdgesOfTheValidRange) {
  const std::function<void(BoxSpec&)> edits[] = {
      [](BoxSpec& s) { s.n1 = 1; },  // a vertical line
      [](BoxSpec& s) { s.n2 = 1; },  // a horizontal line
      [](BoxSpec& s) { s.nt = 4; },
      [](BoxSpec& s) {
        s.components = 2;
        s.psd[2] = {};  // w is not needed
      },
      [](BoxSpec& s) {
        s.plane = BoxPlane::kHorizontal;
        s.z_bottom_m = 0.0;  // a texture has no rows above the ground
      },
      [](BoxSpec& s) { s.low_band = low_band(0.1, s.n1 - 1, s.n2 - 1); },
  };
  for (std::size_t i = 0; i < std::size(edits); ++i) {
    BoxSpec s = iec_box_spec(4, 4, 5.0, 5.0, 64, 0.25, CoherenceKind::kIec);
    edits[i](s);
    const auto checked = check_box_spec(s);
    EXPECT_TRUE(checked) << i << ": " << checked.error().message;
    EXPECT_TRUE(generate_box(s, 3)) << i;
  }
}

// --- Layout and determinism -------------------------------------------------------------------

}  // namespace
}  // namespace windlog::wind
