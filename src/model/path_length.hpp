#pragma once
// Internal to the model stage: the walks' scratch is sized by the longest
// path (loop or tree path) of a model.

#include <kinoatlas/model/model.hpp>

#include <algorithm>

namespace kinoatlas::detail {

inline int longest_path(const Model& model) {
  std::size_t n = 0;
  for (const auto& p : model.loops) n = std::max(n, p.size());
  for (const auto& p : model.link_paths) n = std::max(n, p.size());
  return static_cast<int>(n);
}

}  // namespace kinoatlas::detail
