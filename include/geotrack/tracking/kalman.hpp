// SPDX-License-Identifier: MIT
/// @file Constant-velocity Kalman filters of BoT-SORT (XYWH) and ByteTrack (XYAH) with the
/// reference noise model (Ultralytics 8.0.x; paper §3.3), double precision.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "geotrack/core/box.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

namespace detail {
/// Shared constant-velocity algebra (dt = 1) for 8-dimensional states, 4-dimensional measurements.
/// The fixed-size Eigen algebra is costly to compile, so the functions are member templates with
/// an unused parameter, instantiated only where a tracker calls them (docs/architecture.md,
/// "Compile cost").
struct ConstantVelocity8 {
  using State = Eigen::Matrix<double, 8, 1>;
  using Covariance = Eigen::Matrix<double, 8, 8>;
  using Measurement = Eigen::Matrix<double, 4, 1>;
  static constexpr int kStateDim = 8;
  static constexpr int kMeasDim = 4;
  static constexpr double kStdPosition = 1.0 / 20;   ///< sigma_p
  static constexpr double kStdVelocity = 1.0 / 160;  ///< sigma_v

  /// x <- F x, P <- F P F^T + diag(q^2), F = [I I; 0 I].
  template <class = void>
  static void predict_cv(State& x, Covariance& P, const State& q_std) noexcept {
    x.head<4>() += x.tail<4>();
    const Eigen::Matrix4d A = P.topLeftCorner<4, 4>(), B = P.topRightCorner<4, 4>();
    const Eigen::Matrix4d D = P.bottomRightCorner<4, 4>();
    P.topLeftCorner<4, 4>() = A + B + B.transpose() + D;
    P.topRightCorner<4, 4>() = B + D;
    P.bottomLeftCorner<4, 4>() = (B + D).transpose();
    P.diagonal() += q_std.cwiseAbs2();
  }
  /// Standard update with measurement noise diag(r^2): K via a Cholesky solve of S, P - K S K^T.
  template <class = void>
  static void update_cv(State& x, Covariance& P, const Measurement& z, const Measurement& r_std) noexcept {
    Eigen::Matrix4d S = P.topLeftCorner<4, 4>();
    S.diagonal() += r_std.cwiseAbs2();
    const Eigen::LLT<Eigen::Matrix4d> llt(S);
    const Eigen::Matrix<double, 8, 4> K = llt.solve(P.topRows<4>()).transpose();
    x += K * (z - x.head<4>());
    P -= K * S * K.transpose();
  }
};
}  // namespace detail

/// BoT-SORT filter: state (cx, cy, w, h, vcx, vcy, vw, vh), measurement (cx, cy, w, h).
/// Noise std-devs scale with w and h (Ultralytics). Stateless: all functions static.
struct KalmanXywh : detail::ConstantVelocity8 {
  /// Measurement from a float32 top-left box, with the reference's float32 arithmetic.
  [[nodiscard]] static Measurement measure(const std::array<float, 4>& tlwh) noexcept {
    const float cx = tlwh[0] + tlwh[2] / 2, cy = tlwh[1] + tlwh[3] / 2;
    return {cx, cy, tlwh[2], tlwh[3]};
  }
  /// The box of a state (centre, size).
  [[nodiscard]] static Box box(const State& x) noexcept { return {x[0], x[1], x[2], x[3]}; }
  template <class = void>
  static void initiate(const Measurement& z, State& x, Covariance& P) noexcept {
    x << z, Measurement::Zero();
    const double w = z[2], h = z[3];
    State s;
    s << 2 * kStdPosition * w, 2 * kStdPosition * h, 2 * kStdPosition * w, 2 * kStdPosition * h, 10 * kStdVelocity * w,
        10 * kStdVelocity * h, 10 * kStdVelocity * w, 10 * kStdVelocity * h;
    P = s.cwiseAbs2().asDiagonal();
  }
  template <class = void>
  static void predict(State& x, Covariance& P) noexcept {
    const double w = x[2], h = x[3];
    State q;
    q << kStdPosition * w, kStdPosition * h, kStdPosition * w, kStdPosition * h, kStdVelocity * w, kStdVelocity * h,
        kStdVelocity * w, kStdVelocity * h;
    predict_cv(x, P, q);
  }
  template <class = void>
  static void update(State& x, Covariance& P, const Measurement& z) noexcept {
    const double w = x[2], h = x[3];
    const Measurement r(kStdPosition * w, kStdPosition * h, kStdPosition * w, kStdPosition * h);
    update_cv(x, P, z, r);
  }
  /// Tracks not in the Tracked state have their size velocities zeroed before prediction.
  static void freeze_size(State& x) noexcept { x[6] = 0, x[7] = 0; }
  /// Camera-motion compensation by the 2x3 warp [R | t] (previous frame -> this frame), as the
  /// reference applies it: every 2-vector of the state (centre, size and their velocities) is
  /// multiplied by R, the centre shifted by t; P <- R8 P R8^T with R8 = kron(I4, R)
  /// (Ultralytics' GMC; the size is rotated like a vector, which is exact for the
  /// reference's small inter-frame rotations and scales, not a geometric model of a rotated box).
  template <class = void>
  static void apply_warp(State& x, Covariance& P, const Affine2& w) noexcept {
    const Eigen::Matrix2d R = w.leftCols<2>();
    for (int b = 0; b < 4; ++b) x.segment<2>(2 * b) = R * x.segment<2>(2 * b);
    x.head<2>() += w.col(2);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) P.block<2, 2>(2 * a, 2 * b) = R * P.block<2, 2>(2 * a, 2 * b) * R.transpose();
  }
};

/// ByteTrack filter: state (cx, cy, a = w/h, h, velocities), measurement (cx, cy, a, h).
struct KalmanXyah : detail::ConstantVelocity8 {
  [[nodiscard]] static Measurement measure(const std::array<float, 4>& tlwh) noexcept {
    const float cx = tlwh[0] + tlwh[2] / 2, cy = tlwh[1] + tlwh[3] / 2, a = tlwh[2] / tlwh[3];
    return {cx, cy, a, tlwh[3]};
  }
  [[nodiscard]] static Box box(const State& x) noexcept { return {x[0], x[1], x[2] * x[3], x[3]}; }
  template <class = void>
  static void initiate(const Measurement& z, State& x, Covariance& P) noexcept {
    x << z, Measurement::Zero();
    const double h = z[3];
    State s;
    s << 2 * kStdPosition * h, 2 * kStdPosition * h, 1e-2, 2 * kStdPosition * h, 10 * kStdVelocity * h,
        10 * kStdVelocity * h, 1e-5, 10 * kStdVelocity * h;
    P = s.cwiseAbs2().asDiagonal();
  }
  template <class = void>
  static void predict(State& x, Covariance& P) noexcept {
    const double h = x[3];
    State q;
    q << kStdPosition * h, kStdPosition * h, 1e-2, kStdPosition * h, kStdVelocity * h, kStdVelocity * h, 1e-5,
        kStdVelocity * h;
    predict_cv(x, P, q);
  }
  template <class = void>
  static void update(State& x, Covariance& P, const Measurement& z) noexcept {
    const double h = x[3];
    const Measurement r(kStdPosition * h, kStdPosition * h, 1e-1, kStdPosition * h);
    update_cv(x, P, z, r);
  }
  static void freeze_size(State& x) noexcept { x[7] = 0; }
  /// Camera-motion compensation by the 2x3 warp [R | t] (the reference's ByteTrack has none; this
  /// is geotrack's, geometrically right for this state): the centre maps as a point and its
  /// velocity as a vector by R; the aspect a = w / h is kept and the height and its velocity
  /// scale by s = sqrt(|det R|) (a similarity keeps aspects and scales lengths by s);
  /// P <- J P J^T with J = diag(R, 1, s, R, 1, s). A rotation alone leaves a, h and their
  /// variances unchanged. (Rotating the (a, h) pair like a point, as BoT-SORT's filter does with
  /// (w, h), corrupts this state.)
  template <class = void>
  static void apply_warp(State& x, Covariance& P, const Affine2& w) noexcept {
    const Eigen::Matrix2d R = w.leftCols<2>();
    const double s = std::sqrt(std::abs(R.determinant()));
    Covariance J = Covariance::Zero();
    for (int b = 0; b < 2; ++b) {
      J.block<2, 2>(4 * b, 4 * b) = R;
      J(4 * b + 2, 4 * b + 2) = 1.0;
      J(4 * b + 3, 4 * b + 3) = s;
    }
    x = J * x;
    x.head<2>() += w.col(2);
    P = J * P * J.transpose();
  }
};

}  // namespace geotrack::tracking
