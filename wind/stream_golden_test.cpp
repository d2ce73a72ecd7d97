// A golden capture of the independent stream (coherence none), taken from the generator before
// coherence existed: the same configuration, requests and model swap must give the same values.
// Rounding may differ in the last bits where FFTW picks other codelets on another CPU (the
// random numbers are bit-identical everywhere), so the comparison allows 1e-6 m/s.
#include <gtest/gtest.h>

#include <vector>

#include "wind/paper_cases.hpp"
#include "wind/stream.hpp"

namespace windlog::wind {
namespace {

struct GoldenValue {
  std::size_t step, point;
  float u, v;
};

// Steps 0, 37, 74, ... of 3 points; seed 77, 20 Hz, block 1024, hop 128, cut-off 0.1 Hz, case 1,
// then at step 300 a 5 s swap to U = 6 m/s with 1.5 u*.
constexpr GoldenValue kGolden[] = {
    {0, 0, -0.136730492f, -0.609137475f},   {0, 1, -0.0985255912f, 0.589794576f},
    {0, 2, 0.182066292f, 0.260304838f},     {37, 0, -0.227485999f, -0.206980661f},
    {37, 1, 0.104616165f, -1.12139142f},    {37, 2, 0.0329070538f, -0.199789509f},
    {74, 0, -0.331886977f, 0.0404404774f},  {74, 1, -0.200965166f, -0.421878904f},
    {74, 2, -0.159882307f, -0.941294491f},  {111, 0, 0.171668291f, -0.12347161f},
    {111, 1, 0.012330574f, 0.103701562f},   {111, 2, -0.0995751023f, -0.120325357f},
    {148, 0, 0.217688695f, 0.0449970216f},  {148, 1, -0.138001323f, 0.0585346594f},
    {148, 2, 0.0559440367f, 0.699704766f},  {185, 0, 0.250519395f, -0.933456481f},
    {185, 1, 0.220367894f, 0.948320627f},   {185, 2, 0.00322344457f, -1.31146073f},
    {222, 0, -0.27193439f, 0.32598868f},    {222, 1, -0.199098632f, 1.16711211f},
    {222, 2, 0.321818769f, 0.34789452f},    {259, 0, -0.133032128f, 0.668805063f},
    {259, 1, 0.0391917154f, -0.255519629f}, {259, 2, -0.190044478f, 0.23313351f},
    {296, 0, 0.157478467f, -0.666397631f},  {296, 1, -0.113556944f, -1.34942424f},
    {296, 2, -0.467591554f, 0.6111058f},    {333, 0, 0.19714278f, 0.00963848177f},
    {333, 1, -0.103542142f, -0.494620085f}, {333, 2, -0.258264452f, 0.199828729f},
    {370, 0, -0.318172753f, 1.19079041f},   {370, 1, -0.0690440536f, -0.411742926f},
    {370, 2, 0.54444468f, -0.786515653f},   {407, 0, 0.160475105f, 0.783681214f},
    {407, 1, -0.209257096f, -0.232146397f}, {407, 2, -0.494467467f, 1.47795928f},
    {444, 0, 0.0350460671f, -1.42370689f},  {444, 1, -0.0652096495f, 1.68768239f},
    {444, 2, -0.282554656f, -0.151835024f}, {481, 0, 0.136725932f, 0.252918869f},
    {481, 1, -0.239114583f, 0.115070373f},  {481, 2, 0.109407052f, -1.33358288f},
    {518, 0, -0.473294497f, 0.200162038f},  {518, 1, -0.0358084217f, 1.28439558f},
    {518, 2, 0.775463462f, 0.321755409f},   {555, 0, 0.305538446f, 0.114365362f},
    {555, 1, -0.248294711f, -0.557162404f}, {555, 2, 0.180863991f, 0.120708488f},
    {592, 0, 0.0465654209f, 0.416045696f},  {592, 1, 0.500410557f, 0.480638862f},
    {592, 2, -0.228699848f, -0.194915816f},
};

TEST(StreamGolden, TheIndependentStreamIsTheOneBeforeCoherence) {
  SpectrumModel u = paper_case_model(*paper_case_by_name("case1"));
  SpectrumModel v = u;
  v.kind = ModelKind::kKaimalV;
  StreamGenerator::Config c;
  c.points = 3;
  c.dt_s = 0.05;
  c.block_samples = 1024;
  c.hop_samples = 128;
  c.seed = 77;
  c.lowcut_hz = 0.1;
  c.crossover = Crossover::kButterworth2;
  c.coherence.kind = CoherenceKind::kNone;
  auto g = StreamGenerator::create(c, u, v);
  ASSERT_TRUE(g);
  std::vector<float> uo(3 * 600), vo(3 * 600);
  ASSERT_TRUE(g->next(300, std::span(uo).first(900), std::span(vo).first(900)));
  SpectrumModel u2 = u;
  u2.mean_speed_ms = 6.0;
  u2.ustar_ms *= 1.5;
  ASSERT_TRUE(g->set_models(u2, v, 5.0));
  ASSERT_TRUE(g->next(300, std::span(uo).subspan(900), std::span(vo).subspan(900)));
  constexpr float kRounding = 1e-6f;
  for (const GoldenValue& x : kGolden) {
    EXPECT_NEAR(uo[x.step * 3 + x.point], x.u, kRounding) << x.step << "," << x.point;
    EXPECT_NEAR(vo[x.step * 3 + x.point], x.v, kRounding) << x.step << "," << x.point;
  }
}

}  // namespace
}  // namespace windlog::wind
