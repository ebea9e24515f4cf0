// Exciters of the template: every target resolves, one signal drives both sides, and the
// split variant drives them separately.
#include <gtest/gtest.h>

#include "bodies/rigid_system.h"
#include "fem/component_builder.h"
#include "muscles/exciters.h"
#include "muscles/model_muscles.h"
#include "src/core/error.h"
#include "src/template/generator.h"

using namespace orosim;

TEST(Exciters, TemplateExcitersDriveBundlesAndMusclesOnBothSides) {
  const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  auto tongue = fem::buildComponent(t.model.components.at(0), t.tongue, fem::Vec3::Zero(), "template");
  bodies::RigidSystem rs(t.model);
  auto muscles = muscles::addModelMuscles(rs, t.model);
  SimTK::State s = rs.system.realizeTopology();
  const muscles::ExciterSet ex(t.model, tongue.get(), muscles);
  ASSERT_EQ(ex.size(), 27u);  // 15 tongue + 11 jaw/hyoid + IH (infrahyoids)
  std::vector<double> a(ex.size(), 0.0);
  a[ex.index("GGP")] = 0.4;
  a[ex.index("AT")] = 0.7;
  ex.apply(a, tongue.get(), &s, muscles);
  EXPECT_DOUBLE_EQ(tongue->bundles()[tongue->bundleIndex("GGP_L")].activation, 0.4);
  EXPECT_DOUBLE_EQ(tongue->bundles()[tongue->bundleIndex("GGP_R")].activation, 0.4);
  EXPECT_DOUBLE_EQ(tongue->bundles()[tongue->bundleIndex("GGA_L")].activation, 0.0);
  int atOn = 0;
  for (const auto& m : muscles)
    if (m->params().name.rfind("AT_", 0) == 0) atOn += m->getActivation(s) == 0.7;
  EXPECT_EQ(atOn, 2);
  // Split: 15 tongue groups of which 14 bilateral + SL, 12 bilateral jaw/hyoid exciters.
  const core::ModelSpec split = muscles::ExciterSet::splitBilateral(t.model);
  const muscles::ExciterSet ex2(split, tongue.get(), muscles);
  EXPECT_EQ(ex2.size(), 14u * 2 + 1 + 12 * 2);
  std::vector<double> b(ex2.size(), 0.0);
  b[ex2.index("GGP_L")] = 0.3;
  ex2.apply(b, tongue.get(), &s, muscles);
  EXPECT_DOUBLE_EQ(tongue->bundles()[tongue->bundleIndex("GGP_L")].activation, 0.3);
  EXPECT_DOUBLE_EQ(tongue->bundles()[tongue->bundleIndex("GGP_R")].activation, 0.0);
  EXPECT_THROW(ex.apply(std::vector<double>(3, 0.0), tongue.get(), &s, muscles), InputError);
}
