// netcatch/net/mass_split.h — how the contacts held over a closed-form step (contact.stepping:
// analytic, shoot.h) share the mass of the nodes they push (issue 11).
//
// Each held contact c is integrated over the step as its own one-coordinate oscillator
// (contact_oscillator.h). Contacts on one node push the same node, so each sees the node through
// its load (after Tonge, Benevolenskiy, Voroshilov, "Mass splitting for jitter-free parallel rigid
// body simulation", SIGGRAPH 2012), weighted by the normals' alignment and by the partners' forces:
//   L_ic = sum over held c' on node i of w_ic' max(0, n_c . n_c') s_c' / s_c   (s_c / s_c = 1),
// w_ic' the force's weight on node i (1 - t, t), s_c the contact's force scale (SplitForceScale).
// Node i then moves along n_c by L_ic / m_i per unit impulse of c: k equal aligned contacts act as
// the node's k parallel springs (frequency w sqrt(k)); contacts pushing across each other (a corner)
// do not share the mass; a lone contact keeps its effective mass; a deep contact beside a shallow
// one on the same node sees nearly the node's whole mobility (with equal shares it took 1 / k of the
// node's motion it needed and ended its step several mm deeper than its closed form said, growing
// step by step into a pierce: 20 of the first >= 5 mm depths of fcl/analytic's 30 such draws of 2,000).
//
// Pure arithmetic: no allocation, no state.
#pragma once

#include <cstddef>

#include "netcatch/net/contact.h"

namespace netcatch {

/// The force scale of a held contact for the split: m_eff times its depth at mid-step from the
/// step's start (depth + h / 2 max(0, rate)), at least `min_depth` (a contact that starts inside the
/// step still takes a share).
/// @param mass       kg, the contact's effective mass m_eff
/// @param depth      m, its depth at the step's start (may be <= 0 for one that starts inside)
/// @param rate       m/s, d depth / dt at the step's start (> 0 approaching)
/// @param h          s, the step
/// @param min_depth  m, > 0
/// @return kg m
double SplitForceScale(double mass, double depth, double rate, double h, double min_depth);

/// The loads of the held contacts on their nodes (see above).
/// @param held     C contacts (node_i, node_j, t, normal_W read)
/// @param scale    C force scales (SplitForceScale; > 0)
/// @param load_i   out, C: L of each contact on its node_i
/// @param load_j   out, C: L on its node_j (0 for a node contact)
void SplitLoads(const NetContact* held, std::size_t C, const double* scale, double* load_i, double* load_j);

}  // namespace netcatch
