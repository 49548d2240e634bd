#pragma once
// Thesis §4.1.3: unit-quaternion attitude kinematics, direction cosines and 3-2-1 Euler angles.
//
// Conventions (read before using anything here):
// * A quaternion is an Eigen::Vector4d, SCALAR LAST, q = [q1 q2 q3 q4] = [e sin(Phi/2); cos(Phi/2)]
//   as in Eq. 4.6. q_BL is the attitude of frame B relative to frame L.
// * dcm_from_quat(q_BL) is C_BL of Eq. 4.10: it maps L components to B components,
//   v_B = C_BL v_L (a "passive"/frame-rotation DCM, Shuster convention).
// * quat_multiply(p, q) is the product that composes in the same order as the DCMs:
//       dcm_from_quat(quat_multiply(p, q)) == dcm_from_quat(p) * dcm_from_quat(q)
//   so q_BN = quat_multiply(q_BL, q_LN). Written out (scalar last):
//       (p (x) q)_v = p4 q_v + q4 p_v - p_v x q_v,   (p (x) q)_4 = p4 q4 - p_v . q_v
//   This is Shuster's "natural order" product; it is NOT the Hamilton product (which has
//   +p_v x q_v and composes in the opposite order).
// * quat_error(q_BL, q_BdL) = q_BL (x) conj(q_BdL) = q_BBd, the attitude of the body relative to
//   the desired frame; it reproduces Eq. 4.14 term by term.
// * Euler angles: the 3-2-1 sequence of the thesis' Ch. 5 (spec FLAG-3, S-2): C = Rx(a_x) Ry(a_y)
//   Rz(a_z), first about z, then about the new y, then about the new x. The vector returned is
//   ordered by body axis, [a_x, a_y, a_z] = [roll, pitch, yaw] in aerospace naming for the Ch. 4
//   LVLH frame (x along track, y minus orbit normal, z nadir). Thesis symbols: a_x = gamma,
//   a_y = phi, a_z = alpha (the thesis labels them "yaw", "roll", "pitch" after Ch. 5's frame).
//
// All functions are pure, allocation-free and noexcept.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace hilstation::sim {

using Quaternion = Eigen::Vector4d;  // scalar last [q1 q2 q3 q4]

// Identity attitude [0 0 0 1].
inline Quaternion quat_identity() noexcept { return Quaternion(0.0, 0.0, 0.0, 1.0); }

// Cross-product matrix: skew(a) * b == a.cross(b).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) noexcept {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(),  // Eq. 4.8
      a.z(), 0.0, -a.x(),   // Eq. 4.8
      -a.y(), a.x(), 0.0;   // Eq. 4.8
  return m;
}

// Composition in DCM order (see header comment): C(p (x) q) = C(p) C(q).
inline Quaternion quat_multiply(const Quaternion& p, const Quaternion& q) noexcept {
  const Eigen::Vector3d pv = p.head<3>();
  const Eigen::Vector3d qv = q.head<3>();
  Quaternion r;
  r.head<3>() = p.w() * qv + q.w() * pv - pv.cross(qv);
  r.w() = p.w() * q.w() - pv.dot(qv);
  return r;
}

// Inverse rotation of a unit quaternion: [-q_v; q4].
inline Quaternion quat_conjugate(const Quaternion& q) noexcept {
  return Quaternion(-q.x(), -q.y(), -q.z(), q.w());
}

// q / |q|. A zero quaternion is returned as the identity (never NaN).
inline Quaternion quat_normalized(const Quaternion& q) noexcept {
  const double n = q.norm();
  if (!(n > 0.0)) {
    return quat_identity();
  }
  return q / n;
}

// Principal axis/angle: [e sin(angle/2); cos(angle/2)] (Eq. 4.6). axis need not be unit;
// a zero axis gives the identity.
inline Quaternion quat_from_axis_angle(const Eigen::Vector3d& axis, double angle_rad) noexcept {
  const double n = axis.norm();
  if (!(n > 0.0)) {
    return quat_identity();
  }
  Quaternion q;
  q.head<3>() = axis / n * std::sin(0.5 * angle_rad);  // Eq. 4.6
  q.w() = std::cos(0.5 * angle_rad);                   // Eq. 4.6
  return q;
}

// Error quaternion of the body relative to the desired frame, q_BBd = q_BL (x) conj(q_BdL).
// C(q_e) = C_BL C_BdL^T maps B_d components to B components (spec §5).
inline Quaternion quat_error(const Quaternion& q_BL, const Quaternion& q_BdL) noexcept {
  const Eigen::Vector3d qv = q_BL.head<3>();
  const Eigen::Vector3d qdv = q_BdL.head<3>();
  Quaternion qe;
  qe.head<3>() = q_BdL.w() * qv - q_BL.w() * qdv + skew(qv) * qdv;  // Eq. 4.14 (q_e)
  qe.w() = q_BdL.w() * q_BL.w() + qdv.dot(qv);                      // Eq. 4.14 (q_4e)
  return qe;
}

// The 4x3 matrix Xi(q) = [q4 I + [q_v x]; -q_v^T] of Eq. 4.7 (without the factor 1/2).
inline Eigen::Matrix<double, 4, 3> quat_kinematics_matrix(const Quaternion& q) noexcept {
  Eigen::Matrix<double, 4, 3> xi;
  xi.topRows<3>() = q.w() * Eigen::Matrix3d::Identity() + skew(q.head<3>());  // Eq. 4.7
  xi.row(3) = -q.head<3>().transpose();                                       // Eq. 4.7
  return xi;
}

// dq_BL/dt = 1/2 Xi(q_BL) omega_BL_B, omega_BL_B the rate of B relative to L in B (Eq. 4.7).
// Equivalently 1/2 [omega; 0] (x) q with the product above.
inline Quaternion quat_derivative(const Quaternion& q_BL,
                                  const Eigen::Vector3d& omega_BL_B_rad_s) noexcept {
  return 0.5 * quat_kinematics_matrix(q_BL) * omega_BL_B_rad_s;  // Eq. 4.7
}

// C_BL of Eq. 4.10 (v_B = C_BL v_L). Exact for unit q; the input is not renormalised.
inline Eigen::Matrix3d dcm_from_quat(const Quaternion& q_BL) noexcept {
  const Eigen::Vector3d qv = q_BL.head<3>();
  const double q4 = q_BL.w();
  return (q4 * q4 - qv.squaredNorm()) * Eigen::Matrix3d::Identity()  // Eq. 4.10
         + 2.0 * qv * qv.transpose()                                 // Eq. 4.10
         - 2.0 * q4 * skew(qv);                                      // Eq. 4.10
}

// Inverse of dcm_from_quat for a proper orthogonal C (Shepperd's method, largest pivot).
// The result has q4 >= 0.
inline Quaternion quat_from_dcm(const Eigen::Matrix3d& C) noexcept {
  // C = (q4^2 - |qv|^2) I + 2 qv qv^T - 2 q4 [qv x]; so C23 - C32 = 4 q4 q1, etc.
  const double tr = C.trace();
  Quaternion q;
  if (tr >= C(0, 0) && tr >= C(1, 1) && tr >= C(2, 2)) {
    const double q4 = 0.5 * std::sqrt(1.0 + tr);
    q << (C(1, 2) - C(2, 1)) / (4.0 * q4), (C(2, 0) - C(0, 2)) / (4.0 * q4),
        (C(0, 1) - C(1, 0)) / (4.0 * q4), q4;
  } else if (C(0, 0) >= C(1, 1) && C(0, 0) >= C(2, 2)) {
    const double q1 = 0.5 * std::sqrt(1.0 + 2.0 * C(0, 0) - tr);
    q << q1, (C(0, 1) + C(1, 0)) / (4.0 * q1), (C(0, 2) + C(2, 0)) / (4.0 * q1),
        (C(1, 2) - C(2, 1)) / (4.0 * q1);
  } else if (C(1, 1) >= C(2, 2)) {
    const double q2 = 0.5 * std::sqrt(1.0 + 2.0 * C(1, 1) - tr);
    q << (C(0, 1) + C(1, 0)) / (4.0 * q2), q2, (C(1, 2) + C(2, 1)) / (4.0 * q2),
        (C(2, 0) - C(0, 2)) / (4.0 * q2);
  } else {
    const double q3 = 0.5 * std::sqrt(1.0 + 2.0 * C(2, 2) - tr);
    q << (C(0, 2) + C(2, 0)) / (4.0 * q3), (C(1, 2) + C(2, 1)) / (4.0 * q3), q3,
        (C(0, 1) - C(1, 0)) / (4.0 * q3);
  }
  if (q.w() < 0.0) {
    q = -q;
  }
  return quat_normalized(q);
}

// 3-2-1 Euler angles [a_x, a_y, a_z] (rad) of C_BL = Rx(a_x) Ry(a_y) Rz(a_z) (spec S-2, FLAG-3).
// a_y in [-pi/2, pi/2]; a_x, a_z in (-pi, pi]. At a_y = +-pi/2 (gimbal lock) a_x is returned as 0.
inline Eigen::Vector3d euler321_from_quat(const Quaternion& q_BL) noexcept {
  const Eigen::Matrix3d C = dcm_from_quat(q_BL);
  const double s = std::clamp(-C(0, 2), -1.0, 1.0);
  const double a_y = std::asin(s);  // S-2: phi = -asin(C13)
  constexpr double kLockTolerance = 1e-12;
  if (std::abs(std::abs(s) - 1.0) < kLockTolerance) {
    // Only a_z -/+ a_x is observable; put it all in a_z.
    const double a_z = std::atan2(-C(1, 0), C(1, 1));
    return Eigen::Vector3d(0.0, a_y, a_z);
  }
  const double a_z = std::atan2(C(0, 1), C(0, 0));  // S-2: alpha = atan2(C12, C11)
  const double a_x = std::atan2(C(1, 2), C(2, 2));  // S-2: gamma = atan2(C23, C33)
  return Eigen::Vector3d(a_x, a_y, a_z);
}

// Inverse of euler321_from_quat: q = q_x(a_x) (x) q_y(a_y) (x) q_z(a_z), so that
// C = Rx(a_x) Ry(a_y) Rz(a_z).
inline Quaternion quat_from_euler321(const Eigen::Vector3d& angles_xyz_rad) noexcept {
  const Quaternion qx = quat_from_axis_angle(Eigen::Vector3d::UnitX(), angles_xyz_rad.x());
  const Quaternion qy = quat_from_axis_angle(Eigen::Vector3d::UnitY(), angles_xyz_rad.y());
  const Quaternion qz = quat_from_axis_angle(Eigen::Vector3d::UnitZ(), angles_xyz_rad.z());
  return quat_multiply(qx, quat_multiply(qy, qz));
}

}  // namespace hilstation::sim
