#pragma once
// E14-E16 (docs/physics.md): torque from the yield law and the equivalent cohesion of a
// measured torque. Any consistent units: SI (M in m^3, stresses in Pa, torque
// in N m) or scaled (M* = M / d_p^3, stresses in f_g/d_p^2, torque in f_g d_p).
namespace ws::calib {

/// E15: M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3).
double geometric_factor(double R_o, double R_i, double R_s, double H);

/// E14: T_z^macro = M (mu P_avg + c).
inline double macro_torque(double M, double mu, double p_avg, double c) { return M * (mu * p_avg + c); }

/// E16: c_eq = T_z / M - mu P_avg.
inline double equivalent_cohesion(double torque, double M, double mu, double p_avg) { return torque / M - mu * p_avg; }

}  // namespace ws::calib
