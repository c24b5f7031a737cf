#pragma once
/// @file
/// What a mechanism may not touch: obstacles in the world frame, and which
/// pairs of links and obstacles are checked at what clearance
/// (docs/COLLISIONS.md). A problem holds these; CollisionChecker measures them.

#include <kinoatlas/model/model.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace kinoatlas {

struct Obstacle {
  std::string name;
  Shape shape;  ///< in the world frame
};

using NamePair = std::array<std::string, 2>;  ///< names of links or obstacles

struct CollisionSettings {
  double clearance = 0.005;  ///< m, the least distance of every checked pair, [0, 1]
  /// The pairs to check; unset means every link with shapes against every obstacle.
  std::optional<std::vector<NamePair>> check;
  std::vector<NamePair> ignore;  ///< taken out of the pairs to check
};

inline constexpr double kMaxClearance = 1.0;
/// The most obstacles a problem may have (docs/COLLISIONS.md).
inline constexpr std::size_t kMaxObstacles = 100000;

/// A scene entity is a link (index < model.links.size()) or an obstacle
/// (index - links.size()); a checked pair names two entities.
struct EntityPair {
  int a = 0, b = 0;
};
/// A key for the pair (a, b) of a scene of `entities` entities, in the
/// pairs' count rather than the square of the entities.
inline std::uint64_t entity_pair_key(int a, int b, std::size_t entities) {
  return static_cast<std::uint64_t>(a) * entities + static_cast<std::uint64_t>(b);
}

/// Why `pair` cannot be listed (in `check` when `checked`, else in
/// `ignore`), or "" when it can: unknown names, a pair of an entity with
/// itself; for checked pairs also two obstacles, a link without shapes, two
/// jointed neighbours and pairs that never move relative to each other.
std::string pair_problem(const Model& model, const std::vector<Obstacle>& obstacles, const NamePair& pair,
                         bool checked);

/// The pairs to check, each once, in a fixed order. Assumes every listed
/// pair passed pair_problem.
std::vector<EntityPair> checked_pairs(const Model& model, const std::vector<Obstacle>& obstacles,
                                      const CollisionSettings& settings);

/// -1 when neither a link nor an obstacle has that name.
int entity_index(const Model& model, const std::vector<Obstacle>& obstacles, const std::string& name);
/// "link 'link3'" or "obstacle 'shelf'".
std::string entity_label(const Model& model, const std::vector<Obstacle>& obstacles, int entity);
/// A link's shapes or an obstacle's one shape (views into the arguments).
std::span<const Shape> entity_shapes(const Model& model, const std::vector<Obstacle>& obstacles, int entity);

}  // namespace kinoatlas
