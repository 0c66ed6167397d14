#include "mvtf/attributes/derive.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mvtf/attributes/gradient.hpp"
#include "mvtf/attributes/occlusion.hpp"
#include "mvtf/attributes/seismic.hpp"

using namespace mvtf;
using namespace mvtf::attributes;

TEST(AttributeSpec, ParsesKindAndParameters) {
  const AttributeSpec s = parse_attribute_spec("occlusion:R=40,eta=0.005");
  EXPECT_EQ(s.kind, "occlusion");
  const OcclusionParams p = occlusion_params(s);
  EXPECT_EQ(p.radius, 40);
  EXPECT_DOUBLE_EQ(p.eta, 0.005);
  EXPECT_EQ(parse_attribute_spec("gradmag").params.size(), 0u);
  const LocalStatisticsParams st = statistics_params(parse_attribute_spec("stats:conf=0.001,rmax=5"));
  EXPECT_DOUBLE_EQ(st.confidence, 0.001);
  EXPECT_EQ(st.r_max, 5);
  EXPECT_DOUBLE_EQ(st.normality_level, 0.999);
}

// Bounds that keep a job's cost in reach (stats:rmax=2000 grew memory at 17 MB/s before
// its first progress step, and r_max² overflowed int above 46 340).
TEST(AttributeSpec, CostlyParameters_OutOfBoundsNameTheField) {
  const auto message = [](const std::string& text) {
    try {
      const AttributeSpec s = parse_attribute_spec(text);
      return std::string("accepted");
    } catch (const ArgumentError& e) {
      EXPECT_EQ(e.field(), "--attr") << text;
      return e.message();
    }
  };
  EXPECT_NE(message("stats:rmax=2000").find("rmax must be in 1..32"), std::string::npos);
  EXPECT_NE(message("stats:rmax=50000").find("rmax must be in 1..32"), std::string::npos);
  EXPECT_EQ(message("stats:rmax=32"), "accepted");
  EXPECT_NE(message("semblance:traces=17").find("traces must be in 0..16"), std::string::npos);
  EXPECT_NE(message("phase_entropy:samples=65").find("samples in 0..64"), std::string::npos);
  EXPECT_EQ(message("semblance:traces=16,samples=64"), "accepted");
}

TEST(AttributeSpec, SizeRange_AcceptsDashAndDotsAndNegatives) {
  auto range = [](const std::string& text) {
    return *size_params(parse_attribute_spec("size:range=" + text)).intensity_range;
  };
  EXPECT_FLOAT_EQ(range("250-500").min, 250);
  EXPECT_FLOAT_EQ(range("250-500").max, 500);
  EXPECT_FLOAT_EQ(range("-1000--200").min, -1000);
  EXPECT_FLOAT_EQ(range("-1000--200").max, -200);
  EXPECT_FLOAT_EQ(range("1e-3..2e3").min, 0.001f);
  EXPECT_FLOAT_EQ(range("1e-3..2e3").max, 2000);
  const SizeParams p = size_params(parse_attribute_spec("size:min=3,max=20,polarity=dark"));
  EXPECT_DOUBLE_EQ(p.min_radius, 3);
  EXPECT_EQ(p.polarity, BlobPolarity::dark);
}

TEST(AttributeSpec, Malformed_ThrowNamingTheField) {
  for (const char* text :
       {"curvature", "occlusion:radius=3", "occlusion:R=abc", "occlusion:R=2.5", "stats:conf=1", "size:range=500-250",
        "size:range=7", "occlusion:R", "occlusion:R=1,R=2", "size:polarity=up", "size:min=10,max=5",
        "instantaneous:bins=4", "semblance:traces=-1", "semblance:samples=1.5", "semblance:width=3",
        "phase_entropy:bins=1", "phase_entropy:bins=5000", "phase_entropy:samples=-2"}) {
    try {
      const AttributeSpec s = parse_attribute_spec(text);
      if (s.kind == "occlusion") occlusion_params(s);
      if (s.kind == "stats") statistics_params(s);
      if (s.kind == "size") size_params(s);
      if (s.kind == "semblance") semblance_params(s);
      if (s.kind == "phase_entropy") phase_entropy_params(s);
      ADD_FAILURE() << text << " was accepted";
    } catch (const ArgumentError& e) {
      EXPECT_EQ(e.field(), "--attr") << text;
    }
  }
}

TEST(Derive, AddsTheNamedAttributesComputedFromTheSource) {
  Grid g;
  g.dims = {10, 9, 8};
  Volume<float> v(g);
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>((i * 7919) % 101);
  const Volume<float> expected_grad = gradient_magnitude(v.view());
  const Volume<float> expected_occ = occlusion(v.view(), {2, 0.5});
  MultiVolume mv(g);
  mv.add("value", std::move(v));
  derive(mv, "value", parse_attribute_spec("gradmag"));
  derive(mv, "value", parse_attribute_spec("occlusion:R=2,eta=0.5"));
  derive(mv, "value", parse_attribute_spec("stats:rmax=2,radius=1"));
  EXPECT_EQ(mv.names(), (std::vector<std::string>{"value", "gradmag", "occlusion", "mean", "stddev", "stats_radius"}));
  for (std::int64_t i = 0; i < expected_grad.size(); ++i) {
    ASSERT_EQ((*mv["gradmag"].volume)[i], expected_grad[i]);
    ASSERT_EQ((*mv["occlusion"].volume)[i], expected_occ[i]);
  }
  EXPECT_THROW(derive(mv, "value", parse_attribute_spec("gradmag")), ArgumentError);
  EXPECT_THROW(derive(mv, "nope", parse_attribute_spec("size")), ArgumentError);
}

// The seismic kinds give what the kernels give with the same windows, under the names
// `mvtf synth seismic` uses; the defaults are the kernels'.
TEST(Derive, SeismicKinds_EqualTheKernels) {
  Grid g;
  g.dims = {7, 6, 40};
  Volume<float> amp(g);
  for (std::int64_t i = 0; i < amp.size(); ++i)
    amp[i] = static_cast<float>(std::sin(0.7 * static_cast<double>(i % 40) + 0.1 * static_cast<double>(i / 40 % 7)) +
                                0.01 * static_cast<double>((i * 7919) % 13));
  Volume<float> env(g), phase(g), semb(g), ent(g), ent_default(g);
  hilbert_envelope_phase(amp.view(), env.view(), phase.view());
  semblance(amp.view(), semb.view(), 2, 3);
  phase_entropy(phase.view(), ent.view(), 8, 1, 2);
  phase_entropy(phase.view(), ent_default.view());
  MultiVolume mv(g);
  mv.add("amplitude", std::move(amp));
  derive(mv, "amplitude", parse_attribute_spec("instantaneous"));
  derive(mv, "amplitude", parse_attribute_spec("semblance:traces=2,samples=3"));
  derive(mv, "amplitude", parse_attribute_spec("phase_entropy:bins=8,traces=1,samples=2"));
  EXPECT_EQ(mv.names(),
            (std::vector<std::string>{"amplitude", "inst_amplitude", "inst_phase", "semblance", "phase_entropy"}));
  for (std::int64_t i = 0; i < env.size(); ++i) {
    ASSERT_EQ((*mv["inst_amplitude"].volume)[i], env[i]);
    ASSERT_EQ((*mv["inst_phase"].volume)[i], phase[i]);
    ASSERT_EQ((*mv["semblance"].volume)[i], semb[i]);
    ASSERT_EQ((*mv["phase_entropy"].volume)[i], ent[i]);
  }
  MultiVolume defaults(g);
  defaults.add("amplitude", Volume<float>(*mv["amplitude"].volume));
  derive(defaults, "amplitude", parse_attribute_spec("phase_entropy"));
  for (std::int64_t i = 0; i < env.size(); ++i) ASSERT_EQ((*defaults["phase_entropy"].volume)[i], ent_default[i]);
  EXPECT_THROW(derive(mv, "amplitude", parse_attribute_spec("semblance")), ArgumentError);  // exists
}
