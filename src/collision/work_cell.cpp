#include <kinoatlas/collision/work_cell.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

namespace kinoatlas {

int entity_index(const Model& model, const std::vector<Obstacle>& obstacles, const std::string& name) {
  const int link = model.link_index(name);
  if (link >= 0) return link;
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    if (obstacles[i].name == name) return static_cast<int>(model.links.size() + i);
  return -1;
}

std::string entity_label(const Model& model, const std::vector<Obstacle>& obstacles, int entity) {
  const int links = static_cast<int>(model.links.size());
  if (entity < links) return fmt::format("link '{}'", model.links[entity].name);
  return fmt::format("obstacle '{}'", obstacles[entity - links].name);
}

std::span<const Shape> entity_shapes(const Model& model, const std::vector<Obstacle>& obstacles, int entity) {
  const int links = static_cast<int>(model.links.size());
  if (entity < links) return model.links[entity].shapes;
  return {&obstacles[entity - links].shape, 1};
}

namespace {

// The joint between two links, or -1.
int joint_between(const Model& model, int a, int b) {
  for (int j = 0; j < model.nq(); ++j) {
    const Joint& joint = model.joints[j];
    if ((joint.parent == a && joint.child == b) || (joint.parent == b && joint.child == a)) return j;
  }
  return -1;
}

}  // namespace

std::string pair_problem(const Model& model, const std::vector<Obstacle>& obstacles, const NamePair& pair,
                         bool checked) {
  const int links = static_cast<int>(model.links.size());
  int e[2];
  for (int i = 0; i < 2; ++i) {
    e[i] = entity_index(model, obstacles, pair[i]);
    if (e[i] < 0) return fmt::format("unknown link or obstacle '{}'", pair[i]);
  }
  if (e[0] == e[1]) return fmt::format("a pair of '{}' with itself", pair[0]);
  if (!checked) return "";
  for (int i = 0; i < 2; ++i)
    if (e[i] < links && model.links[e[i]].shapes.empty())
      return fmt::format("link '{}' has no shapes to check", pair[i]);
  const bool fixed[2] = {e[0] == 0 || e[0] >= links, e[1] == 0 || e[1] >= links};
  if (fixed[0] && fixed[1])
    return fmt::format("'{}' and '{}' are both fixed (the base or obstacles): they never move", pair[0], pair[1]);
  if (e[0] < links && e[1] < links) {
    const int joint = joint_between(model, e[0], e[1]);
    if (joint >= 0)
      return fmt::format("links '{}' and '{}' are jointed neighbours (joint '{}'), which are never checked", pair[0],
                         pair[1], model.joints[joint].name);
  }
  return "";
}

std::vector<EntityPair> checked_pairs(const Model& model, const std::vector<Obstacle>& obstacles,
                                      const CollisionSettings& settings) {
  const int links = static_cast<int>(model.links.size());
  auto ordered = [](int a, int b) { return a < b ? EntityPair{a, b} : EntityPair{b, a}; };
  // Names looked up in a map, not by a search of the obstacles per name.
  std::unordered_map<std::string_view, int> index;
  if (settings.check || !settings.ignore.empty())
    for (std::size_t o = 0; o < obstacles.size(); ++o) index.emplace(obstacles[o].name, links + static_cast<int>(o));
  const auto entity = [&](const std::string& name) {
    const int link = model.link_index(name);
    if (link >= 0) return link;
    const auto found = index.find(name);
    return found == index.end() ? -1 : found->second;
  };
  std::vector<EntityPair> pairs;
  if (settings.check) {
    for (const NamePair& p : *settings.check) pairs.push_back(ordered(entity(p[0]), entity(p[1])));
  } else {
    for (int l = 1; l < links; ++l)
      if (!model.links[l].shapes.empty())
        for (std::size_t o = 0; o < obstacles.size(); ++o) pairs.push_back({l, links + static_cast<int>(o)});
  }
  // Each pair once, in the order first named, less the ignored ones: sets
  // of keys, linear in the pairs (a work cell may have 10^5 obstacles).
  const auto key = [&](const EntityPair& p) { return entity_pair_key(p.a, p.b, links + obstacles.size()); };
  std::unordered_set<std::uint64_t> skip;
  for (const NamePair& n : settings.ignore) skip.insert(key(ordered(entity(n[0]), entity(n[1]))));
  std::vector<EntityPair> kept;
  for (const EntityPair& p : pairs)
    if (skip.insert(key(p)).second) kept.push_back(p);
  return kept;
}

}  // namespace kinoatlas
