#pragma once
/// @file
/// The numeric types every part of kinoatlas speaks: Eigen vectors and
/// matrices of doubles, and the one random-number engine (seeded by the
/// planner's seed, so that plans are reproducible).

#include <Eigen/Core>

#include <random>

namespace kinoatlas {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

using Rng = std::mt19937_64;

}  // namespace kinoatlas
