#pragma once
/// @file
/// Which of a spatial model's closure rows are independent.
///
/// A spatial loop gives six closure rows, but a loop that moves in a plane,
/// or several loops that share a constraint, give rows that depend on the
/// others: Phi_q would lose rank and the KKT systems would be singular.
/// select_closure_rows finds the dependent ones with a rank-revealing QR
/// (column-pivoting Householder) of Phi_q^T at a closed state and keeps the
/// rest; planar models keep their three rows per loop and are left as they are.

#include <kinoatlas/model/model.hpp>

namespace kinoatlas {

struct ClosureRank {
  int rows = 0;  ///< 6 per loop (3 per loop for a planar model)
  int kept = 0;  ///< independent rows at the state: the model's ne()
};

/// Relative tolerance of the rank decision: a row whose pivot is below
/// kClosureRankTolerance times the largest is dependent.
inline constexpr double kClosureRankTolerance = 1e-9;

/// Keeps the rows of all 6 per loop that are independent at configuration q
/// (which should close the loops); sets model.closure_rows, in ascending
/// order. Returns how many there were and how many remain.
ClosureRank select_closure_rows(Model& model, const VecX& q);

}  // namespace kinoatlas
