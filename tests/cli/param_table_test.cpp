// Every setting of the one parameter table (core/param_table.cpp) reaches
// each surface that shows settings: a scene's "params" (read and saved), a
// photo's own "params", the command line and report.json. A new line of the
// table is covered here without a line of this test.
#include "cli/cli_harness.h"

#include "core/param_table.h"
#include "io/scene.h"

#include <cmath>
#include <sstream>

namespace morphotex::testing {
namespace {

using ParamTable = CliTest;

/// A value the entry accepts that is not its default.
double other_value(const core::ParamInfo& info) {
  const double fallback = info.fallback();
  const double base = info.automatic && fallback == *info.automatic ? 3.0 : fallback;
  for (const double candidate : {base * 0.5, base * 1.5, info.low + (std::min(info.high, 1e3) - info.low) * 0.25}) {
    const double v = info.integer() ? std::round(candidate) : candidate;
    if (v != fallback && info.check(v).empty()) return v;
  }
  ADD_FAILURE() << info.key << ": no value other than its default found";
  return fallback;
}

/// A number as typed on a command line, every digit kept.
std::string typed(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

/// The report's value of the entry: photo 0's at the top, photo k's in "photos".
double reported(const json& report, const core::ParamInfo& info, int photo = -1) {
  const json& params = photo < 0 ? report["params"] : report["photos"][photo]["params"];
  EXPECT_TRUE(params.contains(std::string(info.key))) << info.key << " is missing from " << params.dump();
  return params.value(std::string(info.key), std::nan(""));
}

TEST_F(ParamTable, EverySettingReachesTheSceneFileTheCommandLineAndTheReport) {
  ASSERT_GE(core::param_table().size(), 10u);
  const fs::path out = work_ / "out";
  const std::string fast = " --out " + out.string() + " --no-preview --threads 1";
  for (const core::ParamInfo& info : core::param_table()) {
    SCOPED_TRACE(std::string(info.key));
    const double value = other_value(info);
    const std::string key(info.key);
    // Iterations: the value itself; every other setting: one step is enough to see it reported.
    const std::string steps = key == "iterations" ? "" : " --iterations 1";

    // The scene's "params".
    json doc = scene_;
    doc["params"][key] = value;
    const fs::path scene = write_scene(doc);
    Outcome r = run("solve " + scene.string() + fast + steps, work_);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_DOUBLE_EQ(reported(json::parse(slurp(out / "report.json")), info), value) << "from the scene file";

    // The flag, over the scene's value.
    const double flagged = info.integer() ? value + 1 : value * 1.125;
    if (info.check(flagged).empty()) {
      r = run("solve " + scene.string() + fast + steps + " " + std::string(info.flag) + " " + typed(flagged),
              work_);
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_DOUBLE_EQ(reported(json::parse(slurp(out / "report.json")), info), flagged) << info.flag;
    }
    // A refused value names the flag.
    r = run("solve " + scene.string() + fast + " " + std::string(info.flag) + " " + typed(info.low - 2), work_);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(std::string(info.flag) + ":"), std::string::npos) << r.err;

    // Saved with the scene (as the viewer saves) and read back.
    io::Scene loaded = io::load_scene(scene.string());
    core::SolverParams params;
    io::apply_scene_params(loaded, params);
    EXPECT_DOUBLE_EQ(info.get(params), value);
    info.set(params, 0, value);
    io::keep_params(params, loaded);
    const json saved = io::scene_to_json(loaded);
    ASSERT_TRUE(saved["params"].contains(key)) << saved["params"].dump();
    EXPECT_DOUBLE_EQ(saved["params"][key].get<double>(), value);
    if (info.integer()) {
      EXPECT_TRUE(saved["params"][key].is_number_integer()) << saved["params"][key];
    }
  }
}

TEST_F(ParamTable, APhotosOwnSettingsApplyToThatPhotoAloneAndWholeSolveOnesAreRefusedThere) {
  // Two photos of the demo: the same picture twice, the second with its own settings.
  json doc = scene_;
  json photo{{"image", doc["image"]}, {"features", doc["features"]}};
  json second = photo;
  json own = json::object();
  for (const core::ParamInfo& info : core::param_table())
    if (info.scope() == core::ParamScope::Photo) own[std::string(info.key)] = other_value(info);
  second["params"] = own;
  doc.erase("image");
  doc.erase("features");
  doc["photos"] = {photo, second};
  const fs::path scene = write_scene(doc);
  const fs::path out = work_ / "out";
  const Outcome r = run("solve " + scene.string() + " --out " + out.string() + " --no-preview --iterations 1", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(out / "report.json"));
  for (const core::ParamInfo& info : core::param_table()) {
    if (info.scope() != core::ParamScope::Photo) continue;
    SCOPED_TRACE(std::string(info.key));
    EXPECT_DOUBLE_EQ(reported(report, info, 0), info.fallback()) << "photo 0 keeps the scene's";
    EXPECT_DOUBLE_EQ(reported(report, info, 1), other_value(info)) << "photo 1 has its own";
  }
  // Saved again, photo 1 keeps its own settings and photo 0 has none.
  io::Scene loaded = io::load_scene(scene.string());
  core::SolverParams params;
  io::apply_scene_params(loaded, params);
  io::keep_params(params, loaded);
  const json saved = io::scene_to_json(loaded);
  EXPECT_FALSE(saved["photos"][0].contains("params")) << saved["photos"][0].dump();
  EXPECT_EQ(saved["photos"][1]["params"].size(), own.size()) << saved["photos"][1].dump();

  // A setting of the whole solve is not a photo's.
  doc["photos"][1]["params"] = {{"alpha", 0.3}};
  const Outcome refused = run("solve " + write_scene(doc).string() + " --out " + out.string(), work_);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("photo 1, params.alpha is a setting of the whole solve"), std::string::npos)
      << refused.err;
}

} // namespace
} // namespace morphotex::testing
