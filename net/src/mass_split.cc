// Mass splitting of the contacts held over a closed-form step. See mass_split.h.
#include "netcatch/net/mass_split.h"

#include <algorithm>

namespace netcatch {

double SplitForceScale(double mass, double depth, double rate, double h, double min_depth) {
  return mass * std::max(depth + 0.5 * h * std::max(0.0, rate), min_depth);
}

void SplitLoads(const NetContact* held, std::size_t C, const double* scale, double* load_i, double* load_j) {
  auto weights = [](const NetContact& ct, double* wi, double* wj) {
    *wi = ct.node_j >= 0 ? 1 - ct.t : 1.0;
    *wj = ct.node_j >= 0 ? ct.t : 0.0;
  };
  for (std::size_t c = 0; c < C; ++c) {
    const NetContact& a = held[c];
    load_i[c] = 0;
    load_j[c] = 0;
    for (std::size_t e = 0; e < C; ++e) {
      const NetContact& o = held[e];
      double wi, wj;
      weights(o, &wi, &wj);
      const double align = std::max(0.0, a.normal_W.dot(o.normal_W)) * (e == c ? 1.0 : scale[e] / scale[c]);
      if (o.node_i == a.node_i) load_i[c] += wi * align;
      if (o.node_j >= 0 && o.node_j == a.node_i) load_i[c] += wj * align;
      if (a.node_j >= 0 && o.node_i == a.node_j) load_j[c] += wi * align;
      if (a.node_j >= 0 && o.node_j >= 0 && o.node_j == a.node_j) load_j[c] += wj * align;
    }
  }
}

}  // namespace netcatch
