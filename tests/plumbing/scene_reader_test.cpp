// The strict scene reader: every kind of bad input is an InputError naming the field and
// what is allowed; overrides go through the same checks.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "plumbing/scene_reader.hpp"

namespace cgc::plumbing {
namespace {

struct Small {
  double density = 0;
  long long cells = 0;
  std::string model;
  Vec3 g;
  std::vector<double> diameters;
};

Small read(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  SceneReader r(SceneReader::with_overrides(YAML::Load(yaml), sets));
  Small s;
  s.density = r.number({"gas.density", std::nullopt, 0.0, 1e5, true, "kg/m^3", "gas density"});
  s.cells = r.integer({"fluid.cells", 10, 1, 1000, "cells"});
  s.model = r.text({"fluid.model", "none", {"none", "uniform"}, "model"});
  s.g = r.vec3({"dem.gravity", Vec3{0, -9.81, 0}, -100, 100, "m/s^2", "gravity"});
  r.records("particles", 0, "particles", [&](SceneReader& p, std::size_t) {
    s.diameters.push_back(p.number({"diameter", std::nullopt, 0.0, 1.0, true, "m", "diameter"}));
  });
  r.reject_unknown();
  return s;
}

std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    read(yaml, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneReader, ReadsValuesAndDefaults) {
  const Small s = read("gas: {density: 1.2}\nparticles: [{diameter: 0.002}, {diameter: 0.006}]\n");
  EXPECT_DOUBLE_EQ(s.density, 1.2);
  EXPECT_EQ(s.cells, 10);
  EXPECT_EQ(s.model, "none");
  EXPECT_DOUBLE_EQ(s.g.y, -9.81);
  ASSERT_EQ(s.diameters.size(), 2u);
  EXPECT_DOUBLE_EQ(s.diameters[1], 0.006);
}

TEST(SceneReader, MissingRequiredFieldIsNamed) {
  EXPECT_EQ(error_of("fluid: {cells: 3}\n"), "gas.density: missing (required: gas density)");
}

TEST(SceneReader, WrongTypeIsNamed) {
  EXPECT_EQ(error_of("gas: {density: heavy}\n"), "gas.density: expected a number, got 'heavy'");
  EXPECT_EQ(error_of("gas: {density: 1}\nfluid: {cells: 2.5}\n"), "fluid.cells: expected an integer, got '2.5'");
  EXPECT_EQ(error_of("gas: 3\n"), "gas: expected a section (a mapping), got '3'");
}

TEST(SceneReader, OutOfRangeNamesTheRange) {
  EXPECT_EQ(error_of("gas: {density: 0}\n"), "gas.density: 0 is out of range; allowed (0, 100000] kg/m^3");
  EXPECT_EQ(error_of("gas: {density: 1}\nparticles: [{diameter: 2}]\n"),
            "particles[0].diameter: 2 is out of range; allowed (0, 1] m");
  EXPECT_EQ(error_of("gas: {density: 1}\nfluid: {model: lbm}\n"), "fluid.model: 'lbm' is not one of none, uniform");
}

TEST(SceneReader, UnknownKeySuggestsTheNearest) {
  EXPECT_EQ(error_of("gas: {density: 1, densitty: 2}\n"), "gas.densitty: unknown key; did you mean 'gas.density'?");
  EXPECT_EQ(error_of("gas: {density: 1}\nparticles: [{diametre: 0.1}]\n"),
            "particles[0].diameter: missing (required: diameter)");
  EXPECT_EQ(error_of("gas: {density: 1}\nparticles: [{diameter: 0.1, colour: red}]\n"),
            "particles[0].colour: unknown key (docs/SCENES.md lists the keys)");
  EXPECT_EQ(error_of("gas: {densty: 1, density: 1}\n"), "gas.densty: unknown key; did you mean 'gas.density'?");
}

TEST(SceneReader, OverridesAreValidatedLikeTheFile) {
  EXPECT_DOUBLE_EQ(read("gas: {density: 1.2}\n", {"gas.density=2.5"}).density, 2.5);
  EXPECT_DOUBLE_EQ(read("gas: {density: 1.2}\n", {"dem.gravity=[0, 0, -1]"}).g.z, -1.0);
  EXPECT_DOUBLE_EQ(read("gas: {density: 1}\nparticles: [{diameter: 0.1}]\n", {"particles.0.diameter=0.3"}).diameters[0], 0.3);
  EXPECT_EQ(error_of("gas: {density: 1.2}\n", {"gas.density=-1"}), "gas.density: -1 is out of range; allowed (0, 100000] kg/m^3");
  EXPECT_EQ(error_of("gas: {density: 1.2}\n", {"gas.dencity=1"}), "gas.dencity: unknown key; did you mean 'gas.density'?");
  EXPECT_EQ(error_of("gas: {density: 1.2}\n", {"novalue"}), "--set: 'novalue' is not of the form key=value");
}

TEST(SceneReader, DescribeCollectsEveryDeclarationOnce) {
  SceneReader r(YAML::Node(), true);
  r.number({"a.b", 1.0, 0, 2, false, "m", "first"});
  r.records("list", 1, "entries", [](SceneReader& p, std::size_t) { p.number({"x", std::nullopt, 0, 1, false, "", "x"}); });
  ASSERT_EQ(r.declarations().size(), 3u);
  EXPECT_EQ(r.declarations()[2].path, "list[].x");
  EXPECT_NE(SceneReader::markdown(r.declarations()).find("| `a.b` | number | 1 | [0, 2] | m | first |"), std::string::npos);
}

}  // namespace
}  // namespace cgc::plumbing
