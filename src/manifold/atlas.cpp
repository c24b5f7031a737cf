#include <kinoatlas/manifold/atlas.hpp>
#include <kinoatlas/core/error.hpp>

#include <fmt/format.h>

#include <cmath>

namespace kinoatlas {
namespace {

// Where the atlas is dense a chart is linked with hundreds of neighbours but
// bounded by a few dozen of them: every time its half-planes have doubled
// since the last pass, drop those that others make redundant where the
// atlas looks (its sampling ball and its radius, within a box around both).
void drop_redundant_half_planes(Chart& c, const AtlasSettings& settings) {
  // A pass costs about 80 us however few the half-planes (Qhull's set-up):
  // from 32 on, the throw's plans took 15% longer; from 128 on, no longer.
  constexpr int kFewest = 128;
  if (c.half_plane_count() < std::max(kFewest, 2 * c.half_planes_kept())) return;
  c.drop_redundant_half_planes(std::max(settings.sampling_radius, settings.chart_radius));
}

}  // namespace

Atlas::Atlas(const StateManifold& manifold, AtlasSettings settings)
    : manifold_(&manifold), settings_(settings), centres_(manifold.ambient_dim()) {}

int Atlas::add_chart(const VecX& x, ChartWorkspace& work) {
  MatX basis;
  tangent_basis(*manifold_, x, work, basis);
  return add_chart(x, std::move(basis));
}

int Atlas::add_chart(const VecX& x, MatX basis) {
  if (size() >= settings_.max_charts)
    throw NumericalError(fmt::format("atlas is full ({} charts)", settings_.max_charts));
  const int index = size();
  charts_.emplace_back(*manifold_, x, std::move(basis), settings_.chart_radius);
  // Charts whose balls overlap split the overlap by the bisecting half-plane.
  scaled_ = manifold_->scale().cwiseProduct(x);
  centres_.within(scaled_.data(), 2.0 * settings_.chart_radius, found_);
  centres_.add(scaled_);
  VecX y;
  for (int other : found_) {
    Chart& neighbour = charts_[other];
    neighbour.phi(x, y);
    if (y.norm() >= neighbour.radius() + settings_.chart_radius) continue;  // balls apart
    neighbour.add_half_plane(y, 0.5 * y.squaredNorm(), index);
    drop_redundant_half_planes(neighbour, settings_);
    charts_[index].phi(neighbour.center(), y);
    charts_[index].add_half_plane(y, 0.5 * y.squaredNorm(), other);
  }
  drop_redundant_half_planes(charts_[index], settings_);
  return index;
}

bool Atlas::covers(int index, const VecX& x, VecX& y) const {
  const Chart& c = charts_[index];
  c.phi(x, y);
  if (y.norm() > c.radius() || !c.inside_polytope(y)) return false;
  return tangent_error(c, x, y) <= settings_.chart_error;
}

double Atlas::tangent_error(const Chart& c, const VecX& x, const VecX& y) const {
  return manifold_->scale().cwiseProduct(x - c.center() - c.to_ambient().lazyProduct(y)).norm();
}

bool Atlas::usable(int index, const VecX& x, const MatX& basis, VecX& y) const {
  return covers(index, x, y) && tangent_angle_within(charts_[index].basis(), basis, settings_.chart_angle);
}

int Atlas::switch_chart(int current, const VecX& x, ChartWorkspace& work) {
  // Where the manifold has curved away from the tangent space within the
  // radius, the chart is smaller than its radius said: shrink it, so that
  // later charts are linked with it only where they really overlap.
  VecX y;
  Chart& left = charts_[current];
  left.phi(x, y);
  if (y.norm() <= left.radius() && tangent_error(left, x, y) > settings_.chart_error) left.shrink_radius(y.norm());
  MatX basis;
  tangent_basis(*manifold_, x, work, basis);
  // The neighbour across the half-plane x is furthest beyond usually takes
  // over: try it first, not after every neighbour listed before it.
  const int crossed = y.norm() <= left.radius() ? left.most_violated_half_plane(y) : -1;
  const std::vector<int>& neighbours = left.neighbours();
  if (crossed >= 0 && usable(neighbours[crossed], x, basis, y)) return neighbours[crossed];
  for (int i = 0; i < static_cast<int>(neighbours.size()); ++i)
    if (i != crossed && usable(neighbours[i], x, basis, y)) return neighbours[i];
  return nearby_or_new_chart(current, x, std::move(basis));
}

int Atlas::chart_at(const VecX& x, ChartWorkspace& work) {
  MatX basis;
  tangent_basis(*manifold_, x, work, basis);
  return nearby_or_new_chart(-1, x, std::move(basis));
}

int Atlas::nearby_or_new_chart(int skip, const VecX& x, MatX basis) {
  VecX y;
  scaled_ = manifold_->scale().cwiseProduct(x);
  centres_.within(scaled_.data(), settings_.chart_radius, found_);
  for (int n : found_)
    if (n != skip && usable(n, x, basis, y)) return n;
  return add_chart(x, std::move(basis));
}

VecX Atlas::uniform_in_ball(Rng& rng, double radius) const {
  const int k = manifold_->dim();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  VecX y(k);
  for (int i = 0; i < k; ++i) y[i] = normal(rng);
  const double scale = radius * std::pow(unit(rng), 1.0 / k) / std::max(y.norm(), 1e-300);
  return y * scale;
}

VecX Atlas::sample_target(Rng& rng) const {
  std::uniform_int_distribution<int> pick(0, size() - 1);
  for (;;) {  // a chart's polytope always contains its centre, so this ends
    const Chart& c = charts_[pick(rng)];
    const VecX y = uniform_in_ball(rng, settings_.sampling_radius);
    if (c.inside_polytope(y)) return c.tangent_point(y);
  }
}

bool Atlas::sample_state(Rng& rng, VecX& x, ChartWorkspace& work) const {
  std::uniform_int_distribution<int> pick(0, size() - 1);
  VecX y_back;
  for (;;) {
    const int index = pick(rng);
    const Chart& c = charts_[index];
    const VecX y = uniform_in_ball(rng, c.radius());
    if (!c.inside_polytope(y)) continue;
    // Within the chart's region: psi converged and the manifold stays near
    // the tangent space there.
    return c.psi(*manifold_, y, x, work, settings_.newton) && covers(index, x, y_back);
  }
}

}  // namespace kinoatlas
