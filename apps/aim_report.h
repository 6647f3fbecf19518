// apps/aim_report.h — the aiming lines `netcatch net` and `netcatch shoot` print (issue 14, D2):
// the net centre's path along the gun axis (net/aim.h) at a few ranges, and where the corner-hull
// envelope test (paper section V-D, net/envelope.h) calls a static target capturable, on the gun
// axis and on the centre's path.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "netcatch/net/aim.h"
#include "netcatch/net/envelope.h"
#include "netcatch/net/opening.h"

namespace netcatch::apps {

/// Prints how far the net opens (net/opening.h, the summary also in stats.json `opening`) in place
/// of its state at the end of the window, when it has long collapsed.
inline void PrintOpeningReport(const NetShotResult& r, const LaunchParams& launch) {
  const std::vector<OpeningSample> h = OpeningHistory(r.model, r.trajectory, launch.direction);
  const OpeningMeter meter(r.model);
  const OpeningSummary s = SummariseOpening(h, meter.nominal_area(), meter.pocket_depth());
  std::printf("  opening: largest mouth %.0f %% of nominal at %.3f s, %.2f m along the axis", 100 * s.max_mouth_fraction,
              s.t_at_max, s.axial_distance_at_max);
  if (s.open_to > s.open_from) std::printf("; >= 60 %% open over %.2f-%.2f m", s.open_from, s.open_to);
  else std::printf("; never 60 %% open");
  std::printf("; at 4 / 5 / 6 / 8 m: %.0f / %.0f / %.0f / %.0f %%\n", 100 * s.fraction_at[0], 100 * s.fraction_at[1],
              100 * s.fraction_at[2], 100 * s.fraction_at[3]);
}

/// Prints the table and the spans for a free flight `free` of launch `launch`.
inline void PrintAimReport(const NetShotResult& free, const LaunchParams& launch) {
  const CentrePath path = NetCentrePath(free, launch);
  std::printf("  net centre (knot grid's centre of mass) along the gun axis; reach %.2f m at %.3f s:\n", path.reach,
              path.reach_time);
  std::printf("    %8s %9s %10s %9s   %s\n", "range_m", "arrive_s", "lateral_m", "drop_m", "world x, y, z (m)");
  for (double R : {2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0}) {
    const CentreAtRange c = CentrePathAt(path, launch, R);
    if (!c.reached) continue;
    std::printf("    %8.1f %9.4f %10.4f %9.4f   %.4f, %.4f, %.4f\n", R, c.t, c.lateral(), c.drop(), c.p_W.x(),
                c.p_W.y(), c.p_W.z());
  }
  try {
    const EnvelopeModel env(CornerTrackFromShot(free, launch));
    double a0, a1, p0, p1;
    CapturableSpanOnAxis(env, a0, a1);
    CapturableSpan(
        env,
        [&](double x) {
          const CentreAtRange c = CentrePathAt(path, launch, x);
          return c.reached ? c.p_S : Eigen::Vector3d(x, 1e9, 1e9);  // never reached: outside A
        },
        p0, p1);
    auto span = [](double lo, double hi) {
      static char b[2][48];
      static int i = 0;
      i ^= 1;
      if (lo < 0) std::snprintf(b[i], sizeof b[i], "nowhere");
      else std::snprintf(b[i], sizeof b[i], "%.2f-%.2f m", lo, hi);
      return b[i];
    };
    std::printf("  corner-hull envelope (paper V-D; over-fires, README): a static target is capturable on the gun "
                "axis %s, on the centre's path %s\n",
                span(a0, a1), span(p0, p1));
  } catch (const std::exception& e) {
    std::printf("  corner-hull envelope: not available (%s)\n", e.what());
  }
}

}  // namespace netcatch::apps
