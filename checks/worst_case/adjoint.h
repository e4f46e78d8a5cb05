#pragma once
/// @file
/// Exact gradients of sampled trajectory functionals by a discrete adjoint whose step and
/// sample Jacobians come from forward-mode AutoDiff (fixed size, no allocation) through the
/// scalar-templated dynamics. No finite differences.
///
/// A system with state x (NX) and an input w (NW) held over each step:
///   x_{k+1} = Phi_k(x_k, w_{j(k)}),   g_k = g_k(x_k, w_{j(k)}),   k = 0..N
/// where j(k) is the parameter block of step k (or -1: no input). For any weights c_k,
/// J = sum_k c_k g_k has the gradient
///   lambda_N = c_N dg_N/dx,  lambda_k = A_k^T lambda_{k+1} + c_k dg_k/dx,
///   dJ/dw_j = sum_{k: j(k) = j} (B_k^T lambda_{k+1} + c_k dg_k/dw),   dJ/dx_0 = lambda_0,
/// with A_k = dPhi_k/dx, B_k = dPhi_k/dw from one AutoDiff evaluation of the step on NX + NW
/// partials.
///
/// `System` must provide, for Scalar = double and Scalar = AutoDiff<NX + NW>:
///   int num_steps() const;                 // N
///   int Block(int k) const;                // j(k) in [0, blocks) or -1
///   template <class S> Eigen::Matrix<S, NX, 1> Step(int k, const Eigen::Matrix<S, NX, 1>& x,
///                                                   const Eigen::Matrix<S, NW, 1>& w) const;
///   template <class S> S Sample(int k, const Eigen::Matrix<S, NX, 1>& x,
///                               const Eigen::Matrix<S, NW, 1>& w) const;

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "checks/parallel/thread_pool.h"

namespace shoal::checks {

template <int N>
using AutoDiffN = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// Weights c_k of a functional J = sum c_k g_k; only the listed samples contribute.
using SampleWeights = std::vector<std::pair<int, double>>;

template <int NX, int NW>
class AdjointTrajectory {
 public:
  using X = Eigen::Matrix<double, NX, 1>;
  using W = Eigen::Matrix<double, NW, 1>;
  static constexpr int kPartials = NX + NW;
  using AD = AutoDiffN<kPartials>;
  using XA = Eigen::Matrix<AD, NX, 1>;
  using WA = Eigen::Matrix<AD, NW, 1>;

  /// Forward pass in double: the states x_0..x_N and the samples g_0..g_N.
  /// @param w one input per block (the blocks' values).
  template <class System>
  static void Forward(const System& sys, const X& x0, const std::vector<W>& w,
                      std::vector<X>* states, std::vector<double>* samples) {
    const int n = sys.num_steps();
    states->resize(static_cast<std::size_t>(n) + 1);
    samples->resize(static_cast<std::size_t>(n) + 1);
    (*states)[0] = x0;
    for (int k = 0; k <= n; ++k) {
      const W wk = Input(sys, w, k);
      (*samples)[static_cast<std::size_t>(k)] =
          sys.template Sample<double>(k, (*states)[static_cast<std::size_t>(k)], wk);
      if (k < n)
        (*states)[static_cast<std::size_t>(k) + 1] =
            sys.template Step<double>(k, (*states)[static_cast<std::size_t>(k)], wk);
    }
  }

  /// Gradient of sum c_k g_k with respect to the blocks' inputs and x_0, along the trajectory
  /// from x0. The states come from the double forward pass (the trajectory the objective
  /// evaluates); the step Jacobians A_k, B_k, one AutoDiff evaluation of the step each at the
  /// stored x_k, are independent of one another and run on `threads` threads (contiguous
  /// ranges of k). The result does not depend on the thread count.
  template <class System>
  static void Gradient(const System& sys, const X& x0, const std::vector<W>& w,
                       const SampleWeights& weights, std::vector<W>* grad_w, X* grad_x0,
                       int threads = 1) {
    const int n = sys.num_steps();
    std::vector<Eigen::Matrix<double, NX, NX>> A(static_cast<std::size_t>(n));
    std::vector<Eigen::Matrix<double, NX, NW>> B(static_cast<std::size_t>(n));
    std::vector<X> x;
    std::vector<double> unused;
    Forward(sys, x0, w, &x, &unused);
    const auto jacobians = [&](int begin, int end) {
      for (int k = begin; k < end; ++k) {
        XA xa;
        WA wa;
        Seed(x[static_cast<std::size_t>(k)], Input(sys, w, k), &xa, &wa);
        const XA next = sys.template Step<AD>(k, xa, wa);
        for (int i = 0; i < NX; ++i) {
          A[static_cast<std::size_t>(k)].row(i) =
              next(i).derivatives().template head<NX>().transpose();
          B[static_cast<std::size_t>(k)].row(i) =
              next(i).derivatives().template tail<NW>().transpose();
        }
      }
    };
    const int chunks = std::max(1, std::min(threads, n));
    if (chunks == 1) {
      jacobians(0, n);
    } else {
      parallel::ForEachIndex(static_cast<std::size_t>(chunks), chunks, [&](std::size_t c) {
        const int i = static_cast<int>(c);
        jacobians(static_cast<int>(static_cast<long>(n) * i / chunks),
                  static_cast<int>(static_cast<long>(n) * (i + 1) / chunks));
      });
    }
    // The direct terms c_k dg_k/d(x, w), gathered per sample.
    std::vector<Eigen::Matrix<double, kPartials, 1>> direct(
        static_cast<std::size_t>(n) + 1, Eigen::Matrix<double, kPartials, 1>::Zero());
    for (const auto& [k, c] : weights) {
      if (c == 0.0) continue;
      XA xa;
      WA wa;
      Seed(x[static_cast<std::size_t>(k)], Input(sys, w, k), &xa, &wa);
      const AD g = sys.template Sample<AD>(k, xa, wa);
      direct[static_cast<std::size_t>(k)] += c * g.derivatives();
    }
    grad_w->assign(w.size(), W::Zero());
    X lambda = direct[static_cast<std::size_t>(n)].template head<NX>();
    AddBlock(sys.Block(n), direct[static_cast<std::size_t>(n)].template tail<NW>(), grad_w);
    for (int k = n - 1; k >= 0; --k) {
      const std::size_t ku = static_cast<std::size_t>(k);
      const W from_step = B[ku].transpose() * lambda;
      AddBlock(sys.Block(k), W(from_step + direct[ku].template tail<NW>()), grad_w);
      lambda = A[ku].transpose() * lambda + direct[ku].template head<NX>();
    }
    *grad_x0 = lambda;
  }

 private:
  template <class System>
  static W Input(const System& sys, const std::vector<W>& w, int k) {
    const int j = sys.Block(k);
    return j < 0 ? W(W::Zero()) : w[static_cast<std::size_t>(j)];
  }
  static void AddBlock(int j, const W& value, std::vector<W>* grad_w) {
    if (j >= 0) (*grad_w)[static_cast<std::size_t>(j)] += value;
  }
  static void Seed(const X& x, const W& w, XA* xa, WA* wa) {
    for (int i = 0; i < NX; ++i) (*xa)(i) = AD(x(i), kPartials, i);
    for (int i = 0; i < NW; ++i) (*wa)(i) = AD(w(i), kPartials, NX + i);
  }
};

}  // namespace shoal::checks
