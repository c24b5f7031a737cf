#include <kinoatlas/manifold/metric.hpp>
#include <kinoatlas/core/angle.hpp>

#include <cmath>

namespace kinoatlas {

StateMetric::StateMetric(const StateManifold& manifold)
    : model_(&manifold.model()), weight_(manifold.scale().head(2 * manifold.model().nq())) {
  const int nq = model_->nq();
  for (int i = 0; i < nq; ++i) wraps_.push_back(model_->joints[i].type == JointType::revolute);
  embedding_dim_ = 2 * nq;
  for (bool w : wraps_) embedding_dim_ += w ? 1 : 0;
}

double StateMetric::weighted_difference(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b, int i) const {
  double d = a[i] - b[i];
  if (i < model_->nq() && wraps_[i]) d = wrap_angle(d);
  return weight_[i] * d;
}

double StateMetric::distance(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b) const {
  double sum = 0.0;
  for (int i = 0; i < 2 * model_->nq(); ++i) {
    const double d = weighted_difference(a, b, i);
    sum += d * d;
  }
  return std::sqrt(sum);
}

void StateMetric::difference(Eigen::Ref<const VecX> a, Eigen::Ref<const VecX> b, Eigen::Ref<VecX> out) const {
  for (int i = 0; i < 2 * model_->nq(); ++i) out[i] = weighted_difference(a, b, i);
}

double StateMetric::distance(const VecX& qa, const VecX& va, const VecX& qb, const VecX& vb) const {
  const int nq = model_->nq();
  VecX a(2 * nq), b(2 * nq);
  a << qa, va;
  b << qb, vb;
  return distance(a, b);
}

void StateMetric::embed(Eigen::Ref<const VecX> x, VecX& out) const {
  const int nq = model_->nq();
  out.resize(embedding_dim_);
  int k = 0;
  for (int i = 0; i < nq; ++i) {
    if (wraps_[i]) {
      out[k++] = std::cos(x[i]);
      out[k++] = std::sin(x[i]);
    } else {
      out[k++] = weight_[i] * x[i];
    }
  }
  for (int i = nq; i < 2 * nq; ++i) out[k++] = weight_[i] * x[i];
}

}  // namespace kinoatlas
