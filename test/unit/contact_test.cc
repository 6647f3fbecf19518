// net/contact: penalty contact of thread capsules and node spheres against a target mesh.
// Physics, not just "runs": the penalty law k d against a box with a known depth, Newton's third
// law for force and torque (linear and angular momentum of net + target), zero work for a far
// net with no narrow-phase call, no adhesive damping while separating, Coulomb friction opposing
// the slip within the cone, and frame covariance under a rigid motion of everything.
#include "netcatch/net/contact.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "netcatch/core/config.h"
#include "netcatch/core/mesh.h"
#include "netcatch/net/net_model.h"

namespace netcatch {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kThreadRadius = 0.0005;  // m
constexpr double kNodeMass = 2e-4;        // kg, about a default knot

// Closed, outward-oriented box centred at the origin with half-extents h (12 triangles). The top
// face z = +h.z is split along its diagonal, so a thread across its centre touches two triangles.
TriangleMesh BoxMesh(const Vector3d& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Each face as a quad going round it; orientation fixed below from the outward direction.
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    const Vector3d centre = 0.25 * (m.vertices[q[0]] + m.vertices[q[1]] + m.vertices[q[2]] + m.vertices[q[3]]);
    for (const std::array<int, 3> t : {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
      const Vector3d n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
      if (n.dot(centre) >= 0)
        m.triangles.push_back(t);
      else
        m.triangles.push_back({t[0], t[2], t[1]});
    }
  }
  return m;
}

// A one-thread "net": nodes 0 and 1 joined by thread 0.
NetModel OneThreadNet() {
  NetModel m;
  m.num_nodes = 2;
  m.ti = {0};
  m.tj = {1};
  m.thread_radius = kThreadRadius;
  m.mass = {kNodeMass, kNodeMass};
  m.inv_mass = {1 / kNodeMass, 1 / kNodeMass};
  return m;
}

// A flat ns x ns grid net (only the topology Compute reads), nodes on the plane z = z0.
NetModel GridNet(int ns) {
  NetModel m;
  m.ns = ns;
  m.num_knots = m.num_nodes = ns * ns;
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) {
      if (b + 1 < ns) { m.ti.push_back(a * ns + b); m.tj.push_back(a * ns + b + 1); }
      if (a + 1 < ns) { m.ti.push_back(a * ns + b); m.tj.push_back((a + 1) * ns + b); }
    }
  m.num_grid_threads = m.num_threads();
  m.thread_radius = kThreadRadius;
  m.mass.assign(m.num_nodes, kNodeMass);
  m.inv_mass.assign(m.num_nodes, 1 / kNodeMass);
  return m;
}

std::vector<double> GridPositions(int ns, double side, const Vector3d& centre) {
  std::vector<double> r(3 * ns * ns);
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) {
      const int i = a * ns + b;
      r[3 * i + 0] = centre.x() + side * (a / double(ns - 1) - 0.5);
      r[3 * i + 1] = centre.y() + side * (b / double(ns - 1) - 0.5);
      r[3 * i + 2] = centre.z();
    }
  return r;
}

Vector3d At(const std::vector<double>& x, int i) { return Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]); }

Vector3d SumForces(const std::vector<double>& f) {
  Vector3d s = Vector3d::Zero();
  for (std::size_t i = 0; i < f.size() / 3; ++i) s += At(f, static_cast<int>(i));
  return s;
}

// Penalty stiffness of a contact, computed here from the node masses: m_eff w^2 with m_eff the
// mass carried by the contact point (the node's; 1/((1-t)^2/m_i + t^2/m_j) along a thread).
double Stiffness(const NetModel& net, const NetContact& c, const ContactParams& p) {
  const double m = c.kind == NetContact::Kind::kNode
                       ? net.mass[c.node_i]
                       : 1.0 / ((1 - c.t) * (1 - c.t) / net.mass[c.node_i] + c.t * c.t / net.mass[c.node_j]);
  return m * p.frequency * p.frequency;
}

TriangleMesh Mavic() { return LoadMesh(DataDir() + "/meshes/target_mavic.obj"); }

const Vector3d kHalf(0.16, 0.12, 0.04);  // m, box half-extents (the Mavic's overall size)

ContactParams Params(bool node_spheres) {
  ContactParams p;
  p.node_spheres = node_spheres;
  return p;
}

TEST(Contact, BoxMeshIsClosedAndOutward) {
  const TriangleMesh box = BoxMesh(kHalf);
  EXPECT_TRUE(IsConsistentlyOriented(box));
  EXPECT_NEAR(SignedVolume(box), 8 * kHalf.prod(), 1e-15);
}

// (a) A thread lying flat 1 mm deep across the centre of the top face: the penalty law f = k d
// upwards with k = m_eff w^2 (m_eff = 2 m: both end nodes carry the midpoint), split evenly
// between its end nodes; the target gets exactly the opposite.
TEST(Contact, FlatThreadGetsPenaltyForceAndTargetTheOpposite) {
  const NetModel net = OneThreadNet();
  const ContactParams p = Params(false);
  NetTargetContact contact(net, BoxMesh(kHalf), p);
  const double R = contact.contact_radius();
  EXPECT_DOUBLE_EQ(R, kThreadRadius + p.thickness);
  const double depth = 0.001;
  const double z = kHalf.z() + R - depth;  // axis height: the capsule surface is 1 mm into the top
  const std::vector<double> r = {-0.05, 0.01, z, 0.05, 0.01, z}, v(6, 0.0);
  std::vector<double> f(6, 0.0);
  const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());

  ASSERT_EQ(res.num_contacts, 1);
  ASSERT_EQ(contact.contacts().size(), 1u);
  const NetContact& c = contact.contacts()[0];
  EXPECT_EQ(c.kind, NetContact::Kind::kThread);
  EXPECT_NEAR(c.depth, depth, 1e-12);
  EXPECT_NEAR(res.max_penetration, depth, 1e-12);
  EXPECT_NEAR((c.normal_W - Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR(c.t, 0.5, 1e-12);  // evenly loaded: the whole thread is equally deep
  const double fz = Stiffness(net, c, p) * c.depth;
  EXPECT_NEAR(fz, 2 * kNodeMass * p.frequency * p.frequency * depth, 1e-9 * fz);
  EXPECT_NEAR(c.mass, 2 * kNodeMass, 1e-15);
  EXPECT_NEAR((At(f, 0) - Vector3d(0, 0, 0.5 * fz)).norm(), 0, 1e-12 * fz);
  EXPECT_NEAR((At(f, 1) - Vector3d(0, 0, 0.5 * fz)).norm(), 0, 1e-12 * fz);
  // Momentum: the net's forces and the target's cancel.
  EXPECT_LE((SumForces(f) + res.force_W).norm(), 1e-12 * fz);
  EXPECT_NEAR(res.force_W.z(), -fz, 1e-12 * fz);

  // With node spheres, each end node is 1 mm deep too: three primitives push, each sphere with
  // its node's mass (half the thread's m_eff).
  NetTargetContact with_nodes(net, BoxMesh(kHalf), Params(true));
  std::vector<double> f2(6, 0.0);
  const ContactResult res2 = with_nodes.Compute(r.data(), v.data(), RigidPose{}, f2.data());
  EXPECT_EQ(res2.num_contacts, 3);
  EXPECT_NEAR(SumForces(f2).z(), 2 * fz, 1e-9 * fz);
  EXPECT_LE((SumForces(f2) + res2.force_W).norm(), 1e-12 * fz);

  // Just out of reach: no contact, and the mesh-box test already culls it (no FCL call).
  const double z_out = kHalf.z() + R + 1e-4;
  const std::vector<double> r_out = {-0.05, 0.01, z_out, 0.05, 0.01, z_out};
  std::vector<double> f3(6, 0.0);
  const ContactResult res3 = contact.Compute(r_out.data(), v.data(), RigidPose{}, f3.data());
  EXPECT_EQ(res3.num_contacts, 0);
  EXPECT_EQ(res3.narrow_phase_tests, 0);
  EXPECT_EQ(res3.cache_hits, 0);
  EXPECT_EQ(SumForces(f3).norm(), 0.0);
}

// The pierce count (contact.h "Limits"): a capsule whose surface is in the skin but whose axis is
// outside is an ordinary contact; a thread whose segment reaches the top face (d = R exactly, the
// closest distance is 0) is pierced, and so is a node sphere whose centre is on the face; a thread
// wholly deeper than R feels nothing at all (tunnelled), which is why a pierce is worth a warning.
TEST(Contact, AxisReachingTheSurfaceIsCountedAsPierced) {
  const NetModel net = OneThreadNet();
  NetTargetContact threads(net, BoxMesh(kHalf), Params(false));
  NetTargetContact spheres(net, BoxMesh(kHalf), Params(true));
  const double R = threads.contact_radius();
  const std::vector<double> v(6, 0.0);
  auto compute = [&](NetTargetContact& c, const std::vector<double>& r) {
    std::vector<double> f(6, 0.0);
    return c.Compute(r.data(), v.data(), RigidPose{}, f.data());
  };
  const double zs = kHalf.z() + 0.1 * R;  // axis 0.1 R above the top: in the skin, outside the mesh
  const ContactResult skin = compute(threads, {-0.05, 0.01, zs, 0.05, 0.01, zs});
  EXPECT_EQ(skin.num_contacts, 1);
  EXPECT_EQ(skin.pierced, 0);
  EXPECT_LT(skin.max_penetration, R);
  // One end 0.1 R above the top, the other exactly on it: the segment reaches the face, d = R.
  const std::vector<double> touch = {-0.05, 0.01, zs, 0.05, 0.01, kHalf.z()};
  const ContactResult cut = compute(threads, touch);
  EXPECT_EQ(cut.num_contacts, 1);
  EXPECT_EQ(cut.pierced, 1);
  EXPECT_DOUBLE_EQ(cut.max_penetration, R);
  // With node spheres: the thread and node 1 (centre on the face) are pierced, node 0 is not.
  const ContactResult both = compute(spheres, touch);
  EXPECT_EQ(both.num_contacts, 3);
  EXPECT_EQ(both.pierced, 2);
  // Wholly inside, deeper than R from every face: no force at all (tunnelling), nothing counted.
  const double zi = kHalf.z() - 2 * R;
  const ContactResult deep = compute(threads, {-0.05, 0.01, zi, 0.05, 0.01, zi});
  EXPECT_EQ(deep.num_contacts, 0);
  EXPECT_EQ(deep.pierced, 0);
}

// A thread hanging over the edge of the top face: only its inner part is pressed, so the force
// goes mostly to the inner node (centroid of the penetration along the thread), still k d in all.
TEST(Contact, ThreadOverAnEdgeLoadsTheInnerNode) {
  const NetModel net = OneThreadNet();
  const ContactParams p = Params(false);
  NetTargetContact contact(net, BoxMesh(kHalf), p);
  const double depth = 0.001, z = kHalf.z() + contact.contact_radius() - depth;
  // x from 0.10 to 0.30: over the top for x <= 0.16, i.e. t <= 0.3.
  const std::vector<double> r = {0.10, 0.0, z, 0.30, 0.0, z}, v(6, 0.0);
  std::vector<double> f(6, 0.0);
  const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
  ASSERT_EQ(res.num_contacts, 1);
  const NetContact& c = contact.contacts()[0];
  EXPECT_NEAR(c.depth, depth, 1e-12);
  EXPECT_GT(c.t, 0.1);
  EXPECT_LT(c.t, 0.2);
  EXPECT_NEAR(SumForces(f).z(), Stiffness(net, c, p) * depth, 1e-9);
  EXPECT_GT(At(f, 0).z(), 4 * At(f, 1).z());
}

// The schema: keys under `contact.`, bad values rejected with the key path.
TEST(Contact, ParamsSchema) {
  ContactParams p;
  std::vector<FlatField> rows;
  Flattener flat(rows, "contact");
  p.Visit(flat);
  ASSERT_EQ(rows.size(), 14u);
  EXPECT_EQ(rows[0].key, "contact.frequency");
  EXPECT_EQ(rows[0].unit, "rad/s");
  EXPECT_EQ(rows[11].key, "contact.stiffness_mass");  // issue 11 D3, the stiffened skin (off: 0)
  EXPECT_EQ(rows[11].unit, "kg");
  EXPECT_EQ(rows[12].key, "contact.stiff_depth");
  EXPECT_EQ(rows[12].unit, "m");
  EXPECT_EQ(rows[13].key, "contact.stiff_step_fraction");  // the stiffened skin's own substeps (off: 0)
  EXPECT_EQ(p.stiff_step_fraction, 0.0);
  EXPECT_EQ(p.stiffness_mass, 0.008);  // the default contact since 2026-12-25: 8 g beyond 1.5 mm
  EXPECT_EQ(p.stiff_depth, 0.0015);
  YamlReader reader(YAML::Load("frequency: -1"), "contact");
  try {
    p.Visit(reader);
    FAIL() << "negative frequency accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "contact.frequency");
  }
}

// (a') The same on the real Mavic mesh: a thread 1 mm into the body's top (z = 0.03 m). assimp
// reads OBJ coordinates as float, so the top is at 0.03f: depth to ~1e-9 m.
TEST(Contact, ThreadOnMavicBodyTop) {
  const NetModel net = OneThreadNet();
  const ContactParams p = Params(false);
  NetTargetContact contact(net, Mavic(), p);
  const double R = contact.contact_radius(), depth = 0.001;
  const double z = 0.030 + R - depth;
  const std::vector<double> r = {-0.02, -0.01, z, 0.02, 0.01, z}, v(6, 0.0);
  std::vector<double> f(6, 0.0);
  const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
  ASSERT_EQ(res.num_contacts, 1);
  const NetContact& c = contact.contacts()[0];
  EXPECT_NEAR(c.depth, depth, 1e-8);
  EXPECT_NEAR((c.normal_W - Vector3d::UnitZ()).norm(), 0, 1e-12);
  const double k = Stiffness(net, c, p);
  EXPECT_NEAR(SumForces(f).z(), k * c.depth, 1e-12 * k * depth);
  EXPECT_NEAR(SumForces(f).z(), k * depth, 1e-5 * k * depth);
  EXPECT_LE((SumForces(f) + res.force_W).norm(), 1e-12 * k * depth);
}

// A rotated, moving target with friction and several contacts (the default-size grid draped
// into the Mavic).
struct Draped {
  NetModel net = GridNet(19);
  std::vector<double> r, v;
  RigidPose target;
};

Draped MakeDraped() {
  Draped d;
  d.target.p_WT = Vector3d(1.0, -2.0, 3.0);
  d.target.R_WT = Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  d.target.v_WT = Vector3d(0.4, -0.2, 0.1);
  d.target.w_WT = Vector3d(0.5, 1.0, -2.0);
  // Grid in the target's body frame at z = 0.0315 (1 mm of contact skin into the body top; the
  // motors cut through it), then moved with the target.
  const std::vector<double> r_T = GridPositions(19, 0.4, Vector3d(0.003, -0.002, 0.0315));
  d.r.resize(r_T.size());
  d.v.resize(r_T.size());
  for (int i = 0; i < d.net.num_nodes; ++i) {
    const Vector3d pw = d.target.p_WT + d.target.R_WT * At(r_T, i);
    const Vector3d vw(-0.3 + 0.01 * (i % 7), 0.2 - 0.02 * (i % 5), -1.0 + 0.05 * (i % 3));
    for (int x = 0; x < 3; ++x) {
      d.r[3 * i + x] = pw[x];
      d.v[3 * i + x] = vw[x];
    }
  }
  return d;
}

// (b) The torque on the target equals sum (s - p_WT) x (-f) over the contacts, and net + target
// conserve linear and angular momentum: sum_i r_i x F_i + p_WT x F_T + tau_T = 0.
TEST(Contact, TorqueAndAngularMomentum) {
  Draped d = MakeDraped();
  NetTargetContact contact(d.net, Mavic(), Params(true));
  std::vector<double> f(d.r.size(), 0.0);
  const ContactResult res = contact.Compute(d.r.data(), d.v.data(), d.target, f.data());
  ASSERT_GT(res.num_contacts, 5);
  const double scale = res.force_W.norm() + 1.0;

  Vector3d torque = Vector3d::Zero(), force = Vector3d::Zero();
  for (const NetContact& c : contact.contacts()) {
    force -= c.force_W;
    torque += (c.point_W - d.target.p_WT).cross(-c.force_W);
    // The application point is on the primitive's axis.
    if (c.kind == NetContact::Kind::kThread) {
      const Vector3d s = (1 - c.t) * At(d.r, c.node_i) + c.t * At(d.r, c.node_j);
      EXPECT_NEAR((s - c.point_W).norm(), 0, 1e-12);
    }
    EXPECT_GT(c.depth, 0);
    EXPECT_LE(c.depth, 2 * contact.contact_radius() + 1e-12);  // axis at most R inside
  }
  EXPECT_LE((force - res.force_W).norm(), 1e-12 * scale);
  EXPECT_LE((torque - res.torque_W).norm(), 1e-12 * scale);

  Vector3d angular = d.target.p_WT.cross(res.force_W) + res.torque_W;
  for (int i = 0; i < d.net.num_nodes; ++i) angular += At(d.r, i).cross(At(f, i));
  EXPECT_LE(angular.norm(), 1e-11 * scale);
  EXPECT_LE((SumForces(f) + res.force_W).norm(), 1e-12 * scale);
}

// (c) A net 10 m away: nothing, and no narrow-phase call at all.
TEST(Contact, FarNetCostsNoNarrowPhase) {
  const NetModel net = GridNet(19);
  NetTargetContact contact(net, Mavic(), Params(true));
  const std::vector<double> r = GridPositions(19, 2.0, Vector3d(10, 0, 0)), v(r.size(), 1.0);
  std::vector<double> f(r.size(), 0.0);
  const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
  EXPECT_EQ(res.num_contacts, 0);
  EXPECT_EQ(res.narrow_phase_tests, 0);
  EXPECT_EQ(res.broad_phase_candidates, 0);
  EXPECT_EQ(res.force_W.norm(), 0.0);
  EXPECT_EQ(res.torque_W.norm(), 0.0);
  EXPECT_EQ(res.max_penetration, 0.0);
  for (double x : f) EXPECT_EQ(x, 0.0);
  EXPECT_TRUE(contact.contacts().empty());

  // A net whose box surrounds the target but whose threads all pass 0.5 m from it: threads are
  // culled one by one before FCL.
  const std::vector<double> r_ring = GridPositions(19, 2.0, Vector3d(0, 0, 0.5));
  const ContactResult ring = contact.Compute(r_ring.data(), v.data(), RigidPose{}, f.data());
  EXPECT_EQ(ring.narrow_phase_tests, 0);
  EXPECT_EQ(ring.num_contacts, 0);
}

// (d) Damping never pulls: a thread leaving the surface fast feels k d only (f . n > 0); an
// approaching one feels k d + c |v_n|.
TEST(Contact, SeparatingThreadIsNotPulled) {
  const NetModel net = OneThreadNet();
  ContactParams p = Params(false);
  p.damping_ratio = 40.0;  // c |v_n| >> k d at 1 m/s and 1 mm
  NetTargetContact contact(net, BoxMesh(kHalf), p);
  const double depth = 0.001, z = kHalf.z() + contact.contact_radius() - depth;
  const std::vector<double> r = {-0.05, 0.01, z, 0.05, 0.01, z};
  for (double vz : {+1.0, -1.0}) {
    const std::vector<double> v = {0, 0, vz, 0, 0, vz};
    std::vector<double> f(6, 0.0);
    const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
    ASSERT_EQ(res.num_contacts, 1);
    const NetContact& c = contact.contacts()[0];
    const double fn = c.force_W.dot(c.normal_W);
    EXPECT_GT(fn, 0);
    const double m = c.mass, w = p.frequency;
    EXPECT_NEAR(m, 2 * kNodeMass, 1e-15);
    const double expected = m * w * w * depth + (vz < 0 ? 2 * p.damping_ratio * m * w * 1.0 : 0.0);
    EXPECT_NEAR(fn, expected, 1e-9 * expected) << "v_z = " << vz;
    // No slip, no friction (round-off in the normal, amplified by mu f_n / v_s).
    EXPECT_NEAR((c.force_W - fn * c.normal_W).norm(), 0, 1e-9 * fn);
  }
  // The same separation seen from a target moving down (relative velocity is what counts).
  RigidPose moving;
  moving.v_WT = Vector3d(0, 0, -1.0);
  const std::vector<double> v0(6, 0.0);
  std::vector<double> f(6, 0.0);
  contact.Compute(r.data(), v0.data(), moving, f.data());
  EXPECT_NEAR(SumForces(f).z(), Stiffness(net, contact.contacts().at(0), p) * depth, 1e-9);
}

// (e) Sliding: friction opposes the slip, |f_t| <= mu f_n, with the regularised magnitude.
TEST(Contact, FrictionOpposesSlipWithinCone) {
  const NetModel net = OneThreadNet();
  const ContactParams p = Params(false);
  NetTargetContact contact(net, BoxMesh(kHalf), p);
  const double depth = 0.001, z = kHalf.z() + contact.contact_radius() - depth;
  const std::vector<double> r = {-0.05, 0.01, z, 0.05, 0.01, z};
  for (const Vector3d& slip : {Vector3d(0.5, 0, 0), Vector3d(0, -0.003, 0), Vector3d(1, 2, 0)}) {
    const std::vector<double> v = {slip.x(), slip.y(), 0, slip.x(), slip.y(), 0};
    std::vector<double> f(6, 0.0);
    const ContactResult res = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
    ASSERT_EQ(res.num_contacts, 1);
    const Vector3d total = SumForces(f);
    const double fn = total.z();
    const Vector3d ft(total.x(), total.y(), 0);
    EXPECT_NEAR(fn, Stiffness(net, contact.contacts().at(0), p) * depth, 1e-9);
    EXPECT_LT(ft.dot(slip), 0);                                        // opposes the slip
    EXPECT_NEAR(ft.normalized().dot(slip.normalized()), -1.0, 1e-12);  // exactly against it
    EXPECT_LE(ft.norm(), p.friction_coefficient * fn);                 // inside the cone
    const double vs = p.friction_velocity;
    EXPECT_NEAR(ft.norm(), p.friction_coefficient * fn * slip.norm() / std::hypot(slip.norm(), vs), 1e-12);
    // The target is dragged along the slip.
    EXPECT_GT(res.force_W.dot(slip), 0);
  }
}

// (f) Moving target and net together by one rigid motion rotates every force and torque.
TEST(Contact, FrameCovariance) {
  Draped d = MakeDraped();
  NetTargetContact contact(d.net, Mavic(), Params(true));
  std::vector<double> f(d.r.size(), 0.0);
  const ContactResult a = contact.Compute(d.r.data(), d.v.data(), d.target, f.data());
  ASSERT_GT(a.num_contacts, 5);

  const Matrix3d Q = Eigen::AngleAxisd(-1.1, Vector3d(0.2, -1, 0.4).normalized()).toRotationMatrix();
  const Vector3d x(-3.0, 0.7, 5.0);
  RigidPose moved = d.target;
  moved.p_WT = Q * d.target.p_WT + x;
  moved.R_WT = Q * d.target.R_WT;
  moved.v_WT = Q * d.target.v_WT;
  moved.w_WT = Q * d.target.w_WT;
  std::vector<double> r2(d.r.size()), v2(d.v.size()), f2(d.r.size(), 0.0);
  for (int i = 0; i < d.net.num_nodes; ++i) {
    const Vector3d p = Q * At(d.r, i) + x, w = Q * At(d.v, i);
    for (int k = 0; k < 3; ++k) {
      r2[3 * i + k] = p[k];
      v2[3 * i + k] = w[k];
    }
  }
  const ContactResult b = contact.Compute(r2.data(), v2.data(), moved, f2.data());
  EXPECT_EQ(b.num_contacts, a.num_contacts);
  EXPECT_NEAR(b.max_penetration, a.max_penetration, 1e-12);
  const double scale = a.force_W.norm();
  EXPECT_LE((b.force_W - Q * a.force_W).norm(), 1e-9 * scale);
  EXPECT_LE((b.torque_W - Q * a.torque_W).norm(), 1e-9 * (a.torque_W.norm() + scale * 0.2));
  for (int i = 0; i < d.net.num_nodes; ++i)
    EXPECT_LE((At(f2, i) - Q * At(f, i)).norm(), 1e-9 * scale) << "node " << i;
}

// The candidate cache changes no result: a net sliding and sinking over the target in small steps
// gives the same forces with the cache as with a fresh FCL query for every primitive, and the
// cache does save queries.
TEST(Contact, CandidateCacheIsExact) {
  Draped d = MakeDraped();
  ContactParams fresh_p = Params(true);
  fresh_p.candidate_skin = 0;
  NetTargetContact cached(d.net, Mavic(), Params(true)), fresh(d.net, Mavic(), fresh_p);
  int hits = 0, queries_cached = 0, queries_fresh = 0;
  const Vector3d step = d.target.R_WT * Vector3d(0.0007, 0.0004, -0.00013);  // m per call (not landing on R deep)
  for (int k = 0; k < 40; ++k) {
    std::vector<double> r = d.r;
    for (int i = 0; i < d.net.num_nodes; ++i)
      for (int x = 0; x < 3; ++x) r[3 * i + x] += k * step[x];
    std::vector<double> fa(r.size(), 0.0), fb(r.size(), 0.0);
    const ContactResult a = cached.Compute(r.data(), d.v.data(), d.target, fa.data());
    const ContactResult b = fresh.Compute(r.data(), d.v.data(), d.target, fb.data());
    ASSERT_EQ(a.num_contacts, b.num_contacts) << "call " << k;
    EXPECT_GT(a.num_contacts, 0);
    for (std::size_t x = 0; x < fa.size(); ++x) ASSERT_NEAR(fa[x], fb[x], 1e-12) << "call " << k;
    EXPECT_LE((a.force_W - b.force_W).norm(), 1e-12);
    EXPECT_LE((a.torque_W - b.torque_W).norm(), 1e-12);
    EXPECT_EQ(b.cache_hits, 0);
    hits += a.cache_hits;
    queries_cached += a.narrow_phase_tests;
    queries_fresh += b.narrow_phase_tests;
  }
  EXPECT_GT(hits, 0);
  EXPECT_LT(queries_cached, queries_fresh / 3);
}

// Cost of Compute for the 361-node default-size grid, far away and draped (printed, not asserted).
TEST(Contact, Timing) {
  Draped d = MakeDraped();
  NetTargetContact contact(d.net, Mavic(), Params(true));
  const std::vector<double> far = GridPositions(19, 2.0, Vector3d(10, 0, 0));
  std::vector<double> f(d.r.size(), 0.0);
  auto time_us = [&](const std::vector<double>& r, ContactResult& res) {
    const int reps = 200;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) res = contact.Compute(r.data(), d.v.data(), d.target, f.data());
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / reps;
  };
  ContactResult rf, rd;
  const double us_far = time_us(far, rf), us_draped = time_us(d.r, rd);
  ContactParams fresh_p = Params(true);
  fresh_p.candidate_skin = 0;
  NetTargetContact fresh(d.net, Mavic(), fresh_p);
  ContactResult rq;
  const int reps = 50;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < reps; ++k) rq = fresh.Compute(d.r.data(), d.v.data(), d.target, f.data());
  const double us_fresh =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / reps;
  std::printf("[ timing ] far: %.2f us/call (%d narrow-phase); draped, cached: %.1f us/call (%d candidates, "
              "%d FCL calls, %d contacts); draped, FCL every call: %.1f us/call (%d FCL calls)\n",
              us_far, rf.narrow_phase_tests, us_draped, rd.broad_phase_candidates, rd.narrow_phase_tests,
              rd.num_contacts, us_fresh, rq.narrow_phase_tests);
  EXPECT_EQ(rf.narrow_phase_tests, 0);
}

// Issue 11: the sdf narrow phase against the exact one. The draped grid 3.5 mm above the rotor
// discs' tops (contacts on the disc faces, over their rims and on the motors' tops; no thread
// crosses the surface): the same contacts, each depth within 0.25 h (the field's measured
// near-surface error, mesh_sdf_test), the total force within 1 %. Lowered into the body and through
// the motors (threads crossing the surface: the exact path's normal is the pierced face's, the
// field's its gradient there), the figures are printed.
TEST(Contact, SdfMatchesExactOnDrapedNet) {
  ContactParams pe = Params(true), ps = Params(true);
  ps.narrow_phase = "sdf";
  const TriangleMesh mesh = Mavic();
  for (double dz : {0.016, 0.004, 0.0}) {
    Draped d = MakeDraped();
    const Vector3d shift = d.target.R_WT * Vector3d(0, 0, dz);
    for (int i = 0; i < d.net.num_nodes; ++i)
      for (int x = 0; x < 3; ++x) d.r[3 * i + x] += shift[x];
    NetTargetContact exact(d.net, mesh, pe), field(d.net, mesh, ps);
    std::vector<double> fe(d.r.size(), 0.0), fs(d.r.size(), 0.0);
    const ContactResult re = exact.Compute(d.r.data(), d.v.data(), d.target, fe.data());
    const ContactResult rs = field.Compute(d.r.data(), d.v.data(), d.target, fs.data());
    double depth_err = 0;
    int unmatched = 0;
    for (const auto& ce : exact.contacts()) {
      const NetContact* cf = nullptr;
      for (const auto& c : field.contacts())
        if (c.kind == ce.kind && c.index == ce.index) cf = &c;
      if (cf) {
        depth_err = std::max(depth_err, std::abs(cf->depth - ce.depth));
      } else
        ++unmatched;
    }
    const double force_err = (rs.force_W - re.force_W).norm() / re.force_W.norm();
    std::printf("[ sdf ] draped, dz %+.3f: contacts %d / %d (%d of the exact ones unmatched), force %.1f / %.1f N "
                "(difference %.2f %%), largest depth difference %.3f mm, %d field samples\n",
                dz, rs.num_contacts, re.num_contacts, unmatched, rs.force_W.norm(), re.force_W.norm(), 100 * force_err,
                1e3 * depth_err, rs.field_samples);
    if (dz > 0.015) {
      EXPECT_GT(re.num_contacts, 300);
      EXPECT_EQ(rs.num_contacts, re.num_contacts);
      EXPECT_EQ(unmatched, 0);
      EXPECT_LE(depth_err, 0.25 * ps.sdf_cell);
      EXPECT_LT(force_err, 0.01);
      // Newton's third law holds for the field's forces too.
      EXPECT_LE((SumForces(fs) + rs.force_W).norm(), 1e-12 * rs.force_W.norm());
    }
  }
}

// Issue 11: the subset query of the multirate stepping on the primitives NearPrimitives lists
// gives the whole-net query's forces bit for bit (both narrow phases), and the lists hold every
// contacting primitive.
TEST(Contact, SubsetOfNearPrimitivesEqualsWholeNet) {
  for (const char* np : {"fcl", "sdf"}) {
    ContactParams p = Params(true);
    p.narrow_phase = np;
    const Draped d = MakeDraped();
    NetTargetContact whole(d.net, Mavic(), p), subset(d.net, Mavic(), p);
    std::vector<double> fw(d.r.size(), 0.0), fs(d.r.size(), 0.0);
    const ContactResult rw = whole.Compute(d.r.data(), d.v.data(), d.target, fw.data());
    std::vector<int> threads, nodes;
    subset.NearPrimitives(d.r.data(), d.target, 0.0, &threads, &nodes);
    const ContactResult rs = subset.ComputeSubset(d.r.data(), d.v.data(), d.target, fs.data(), threads, nodes);
    ASSERT_GT(rw.num_contacts, 150) << np;
    EXPECT_EQ(rs.num_contacts, rw.num_contacts) << np;
    EXPECT_EQ(fs, fw) << np;
    EXPECT_EQ(rs.force_W, rw.force_W) << np;
    EXPECT_LT(threads.size() + nodes.size(), static_cast<std::size_t>(d.net.num_threads() + d.net.num_nodes)) << np;
  }
}

// Issue 11: a long thread resting lightly on one part of the target while another part crosses it
// between two of its profile samples. The union of the box and a 4 mm plate standing clear of it
// (a rotor disc or an arm seen edge-on); a 0.3 m thread (a corner thread's length) 0.2 mm deep on
// the box's top face at one end, rising to cut the plate midway between its samples 10 and 11
// (t = q / 16, 7.4 mm from either face: no sample comes within R). The exact path finds the
// segment cutting a face (d = R, pierced); the sdf probe must find it too (d within a cell of R,
// pierced), not the light contact at the end. Planted (the refinement next to the deepest
// profile sample only, as before this test): d = 0.20 mm, no pierce: fails.
TEST(Contact, SdfProbeFindsAThinPartCrossingBetweenSamples) {
  TriangleMesh mesh = BoxMesh(kHalf);
  const Vector3d plate_half(0.002, 0.05, 0.035), plate_centre(-0.1 + 0.3 * 10.5 / 16, 0, 0.085);
  const TriangleMesh plate = BoxMesh(plate_half);
  const int offset = static_cast<int>(mesh.vertices.size());
  for (const auto& v : plate.vertices) mesh.vertices.push_back(v + plate_centre);
  for (const auto& t : plate.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const NetModel net = OneThreadNet();
  const double R = kThreadRadius + ContactParams{}.thickness;
  const double z0 = kHalf.z() + R - 0.0002;  // 0.2 mm deep at the thread's end on the box
  const std::vector<double> r = {-0.1, 0, z0, 0.2, 0, z0 + 0.06};
  const std::vector<double> v(6, 0.0);
  RigidPose pose;
  for (const char* np : {"fcl", "sdf"}) {
    ContactParams p = Params(false);
    p.narrow_phase = np;
    NetTargetContact contact(net, mesh, p);
    std::vector<double> f(6, 0.0);
    const ContactResult c = contact.Compute(r.data(), v.data(), pose, f.data());
    ASSERT_EQ(c.num_contacts, 1) << np;
    const NetContact& ct = contact.contacts().front();
    std::printf("[ thin crossing ] %s: depth %.3f mm at t %.3f (R %.1f mm), pierced %d\n", np, 1e3 * ct.depth, ct.t_deep,
                1e3 * R, c.pierced);
    EXPECT_GT(ct.depth, R - p.sdf_cell) << np;
    EXPECT_EQ(c.pierced, 1) << np;
    EXPECT_NEAR(ct.t_deep, 10.5 / 16, 0.01) << np << ": the crossing, not the resting end";
  }
}

// Issue 11: the sdf narrow phase keeps a thread it found untouched (its probe's smallest phi_h above
// R) unprobed while neither end moves by min((phi - R) / K, 0.1 mm) (contact.cc SdfThread). The
// draped net is lowered from 30 mm above (14 mm above the rotor discs) in 500 calls of 0.065 mm
// (a substep's travel at 14 m/s) to 0 mm, so contacts start and spread as in a capture's
// substeps. A persistent contact (with the skip) and a fresh one per call (no history, every
// thread probed) must find the same contacts: the skip keeps every profile sample above R, so a
// contact it sees late is a dip between samples, measured none here; the total forces the same
// and the skip saving samples. Planted bugs: the clearance 3x too large and uncapped, 319 contacts
// seen late, up to 0.40 mm deep, a force 40 % off; the 0.1 mm cap applied whatever phi, 17 late,
// 0.06 mm deep, 0.24 % off.
TEST(Contact, SdfSkipOfUntouchedThreadsSeesContactsInTime) {
  ContactParams p = Params(true);
  p.narrow_phase = "sdf";
  const TriangleMesh mesh = Mavic();
  Draped d = MakeDraped();
  NetTargetContact persistent(d.net, mesh, p);
  const Vector3d down = d.target.R_WT * Vector3d(0.00002, -0.00001, -0.00006);  // m per call
  const Vector3d lift = d.target.R_WT * Vector3d(0, 0, 0.03);
  long samples_persistent = 0, samples_fresh = 0;
  int late = 0, matched = 0;
  double late_depth = 0, force_err = 0;
  for (int k = 0; k < 500; ++k) {
    std::vector<double> r = d.r;
    for (int i = 0; i < d.net.num_nodes; ++i)
      for (int x = 0; x < 3; ++x) r[3 * i + x] += lift[x] + k * down[x];
    NetTargetContact fresh(d.net, mesh, p);
    std::vector<double> fa(r.size(), 0.0), fb(r.size(), 0.0);
    const ContactResult a = persistent.Compute(r.data(), d.v.data(), d.target, fa.data());
    const ContactResult b = fresh.Compute(r.data(), d.v.data(), d.target, fb.data());
    samples_persistent += a.field_samples;
    samples_fresh += b.field_samples;
    for (const NetContact& cb : fresh.contacts()) {
      bool found = false;
      for (const NetContact& ca : persistent.contacts())
        if (ca.kind == cb.kind && ca.index == cb.index) found = true;
      if (found) {
        ++matched;
      } else {
        ++late;
        late_depth = std::max(late_depth, cb.depth);
      }
    }
    if (b.num_contacts > 0) force_err = std::max(force_err, (a.force_W - b.force_W).norm() / b.force_W.norm());
  }
  std::printf("[ sdf skip ] %d contacts matched, %d seen late (deepest %.4f mm), largest force difference %.3f %%, "
              "field samples %ld / %ld\n",
              matched, late, 1e3 * late_depth, 100 * force_err, samples_persistent, samples_fresh);
  EXPECT_GT(matched, 10000);
  EXPECT_EQ(late, 0);
  EXPECT_LT(force_err, 1e-9);
  EXPECT_LT(samples_persistent, samples_fresh);
}

}  // namespace
}  // namespace netcatch
