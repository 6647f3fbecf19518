// Uniform circular formation and separation safety; see formation.h.
#include "netcatch/pursuit/formation.h"

#include <cmath>

namespace netcatch::pursuit {

void FormationParams::Check(const std::string& prefix) const {
  if (!(safety_distance > min_separation))
    throw ConfigError(JoinKey(prefix, "safety_distance"), FormatValue(safety_distance),
                      "must be > formation.min_separation (" + FormatValue(min_separation) + " m)");
}

Formation::Formation(const FormationParams& p, int n, double gun_pitch) : p_(p), n_(n) {
  h_ = p.height_offset.is_auto ? p.radius * std::tan(gun_pitch) : p.height_offset.value;
}

Vec3 Formation::Offset(int i, double t, double widen) const {
  const double phi = (p_.phase_deg + p_.spin_rate_deg * t) * M_PI / 180 + 2 * M_PI * i / n_;
  const double rho = p_.radius * widen;
  return {rho * std::cos(phi), rho * std::sin(phi), h_ * widen};
}

double Formation::YawTowards(const Vec3& p, const Vec3& pt) { return std::atan2(pt.y() - p.y(), pt.x() - p.x()); }

Vec3 Formation::Safety(int i, const std::vector<Vec3>& p, const std::vector<Vec3>& v) const {
  Vec3 a = Vec3::Zero();
  if (!p_.safety) return a;
  const double ds = p_.safety_distance, dm = p_.min_separation;
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const Vec3 r = p[i] - p[j];
    const double d = r.norm();
    if (d >= ds || d < 1e-9) continue;
    const Vec3 n = r / d;
    // Repulsion rising from 0 at d_s; it grows like 1/(d - d_min) near the limit.
    const double x = (ds - d) / (ds - dm);
    const double gap = std::max(d - dm, 0.05 * (ds - dm));
    a += p_.safety_gain * x * (ds - dm) / gap * n;
    const double closing = -(v[i] - v[j]).dot(n);  // > 0 when approaching
    if (closing > 0) a += p_.safety_damping * closing * n;
  }
  // Braking: a pair closing at speed c with gap d - d_min needs a relative deceleration
  // c^2 / (2 (d - d_min)); each of the two takes half. Acts at any distance where it exceeds
  // a tenth of the braking budget, so fast approaches start braking early enough.
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const Vec3 r = p[i] - p[j];
    const double d = r.norm();
    if (d < 1e-9) continue;
    const Vec3 n = r / d;
    const double closing = -(v[i] - v[j]).dot(n);
    if (closing <= 0) continue;
    const double need = BrakingNeed(d, closing);
    if (need > 0.1 * p_.braking_accel) a += 0.5 * need * n;
  }
  return a;
}

Vec3 Formation::Guard(int i, const Vec3& u_in, const std::vector<Vec3>& p, const std::vector<Vec3>& v) const {
  Vec3 u = u_in;
  if (!p_.safety) return u;
  const double ds = p_.safety_distance, dm = p_.min_separation;
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const Vec3 r = p[i] - p[j];
    const double d = r.norm();
    if (d < 1e-9) continue;
    const Vec3 n = r / d;  // away from j
    const double towards = -u.dot(n);
    if (towards <= 0) continue;
    // Inside the safety distance: faded in, in full from halfway. Braking pair: in full.
    double w = d < ds ? std::min(1.0, 2 * (ds - d) / (ds - dm)) : 0.0;
    const double closing = -(v[i] - v[j]).dot(n);
    if (closing > 0 && BrakingNeed(d, closing) > 0.1 * p_.braking_accel) w = 1.0;
    u += w * towards * n;
  }
  return u;
}

double Formation::BrakingNeed(double d, double closing) const {
  return closing * closing / (2 * std::max(d - p_.min_separation - p_.braking_margin, 0.05));
}

}  // namespace netcatch::pursuit
