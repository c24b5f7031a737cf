// The house: no layer includes one above it, and objects that keep a
// reference cannot be built from a temporary (they would dangle).
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <type_traits>

namespace kinoatlas {
namespace {

// Each layer includes only itself and the layers below it (docs/DESIGN.md:
// core <- model <- collision <- manifold <- trajectory <- planning,
// execution <- optimization <- io <- benchmark, view), in the public headers and in the
// sources.
TEST(Layers, NoLayerIncludesOneAboveIt) {
  namespace fs = std::filesystem;
  const std::map<std::string, int> rank{{"core", 0},       {"model", 1},     {"collision", 2}, {"manifold", 3},
                                        {"trajectory", 4}, {"planning", 5},  {"execution", 5}, {"optimization", 6},
                                        {"io", 7},         {"benchmark", 8}, {"view", 8}};
  // <kinoatlas/X/...>, "X/...", "../X/...": the layer X included.
  const std::regex include(R"(^\s*#\s*include\s*[<"](?:kinoatlas/)?(?:\.\./)*([a-z_]+)/)");
  int files = 0;
  for (const char* root : {"include/kinoatlas", "src"})
    for (const auto& [layer, level] : rank) {
      const fs::path dir = fs::path(testing::source_path(root)) / layer;
      if (!fs::exists(dir)) continue;
      for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        const std::string ext = entry.path().extension().string();
        if (!entry.is_regular_file() || (ext != ".hpp" && ext != ".cpp")) continue;
        ++files;
        std::ifstream in(entry.path());
        std::string line;
        for (int n = 1; std::getline(in, line); ++n) {
          std::smatch m;
          if (!std::regex_search(line, m, include)) continue;
          const auto included = rank.find(m[1].str());
          if (included == rank.end()) continue;
          EXPECT_TRUE(included->second < level || included->first == layer)
              << entry.path().string() << ":" << n << ": " << layer << " includes " << included->first;
        }
      }
    }
  EXPECT_GT(files, 100);  // the folders were found
}

// Objects that keep a pointer to what they were built from cannot be built
// from a temporary.
static_assert(!std::is_constructible_v<StateManifold, Model&&, SingularityAvoidance>);
static_assert(!std::is_constructible_v<StateMetric, StateManifold&&>);
static_assert(!std::is_constructible_v<Atlas, StateManifold&&, AtlasSettings>);
static_assert(!std::is_constructible_v<LocalIntegrator, Atlas&&, IntegratorSettings>);
static_assert(!std::is_constructible_v<MotionTree, StateMetric&&, int, int, int>);
static_assert(!std::is_constructible_v<ActuatorStateEstimator, Model&&>);
static_assert(!std::is_constructible_v<ComputedTorque, Model&&, double, double>);
static_assert(std::is_constructible_v<StateManifold, const Model&, SingularityAvoidance>);

}  // namespace
}  // namespace kinoatlas
