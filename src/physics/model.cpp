#include "physics/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stemdem {

Quat frame_along(const Vec3& axis) {
  const Vec3 x = axis.normalized();
  // body z: world Z made perpendicular to x; for a vertical stem fall back to world -X... any
  // perpendicular works, world X keeps it deterministic.
  Vec3 z = Vec3::UnitZ() - x.dot(Vec3::UnitZ()) * x;
  if (z.norm() < 1e-9) z = Vec3::UnitX() - x.dot(Vec3::UnitX()) * x;
  z.normalize();
  const Vec3 y = z.cross(x);
  Mat3 r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Quat(r).normalized();
}

BondParams make_bond_params(const StemMaterial& m, double radius, double rest_length) {
  const double pi = std::numbers::pi;
  const double area = pi * radius * radius;
  const double second_moment = pi * std::pow(radius, 4) / 4.0;  // I
  const double polar_moment = 2.0 * second_moment;               // J
  BondParams b;
  b.rest_length = rest_length;
  b.radius = radius;
  b.k_normal = m.youngs_modulus * area / rest_length;
  b.k_shear = m.shear_factor * m.shear_modulus * area / rest_length;
  b.k_twist = m.shear_modulus * polar_moment / rest_length;
  b.bending.k_elast = m.youngs_modulus * second_moment / rest_length;
  b.bending.k_nl = m.alpha_nl * b.bending.k_elast;
  b.bending.k_unld = m.alpha_unld * b.bending.k_elast;
  b.bending.m_elast = m.elastic_limit * second_moment / radius;
  b.bending.m_rupt = m.modulus_of_rupture * second_moment / radius;
  return b;
}

int append_body(Model& m, BodyParams params, const Vec3& position, const Quat& orientation,
                const std::vector<ClumpSphere>& spheres) {
  const int index = m.body_count();
  params.first_sphere = static_cast<std::int32_t>(m.body_sphere_offset.size());
  params.sphere_count = params.shape == BodyShape::Clump ? static_cast<std::int32_t>(spheres.size()) : 0;
  for (std::int32_t k = 0; k < params.sphere_count; ++k) {
    m.body_sphere_offset.push_back(spheres[static_cast<std::size_t>(k)].centre);
    m.body_sphere_radius.push_back(spheres[static_cast<std::size_t>(k)].radius);
  }
  m.body_first_collider.push_back(m.body_collider_count());
  for (int k = 0; k < std::max<std::int32_t>(1, params.sphere_count); ++k) m.collider_body.push_back(index);
  m.bodies.push_back(std::move(params));
  m.body_initial_position.push_back(position);
  m.body_initial_orientation.push_back(orientation);
  return index;
}

StemIndex append_stem(Model& model, const std::string& name, const StemGeometry& g,
                      const StemMaterial& material) {
  const int segments = g.segments;
  const int first = model.node_count();
  const Vec3 axis = g.end - g.start;
  const double length = axis.norm();
  const double l0 = length / segments;
  const Quat frame = frame_along(axis);
  const StemIndex stem_index = static_cast<StemIndex>(model.stems.size());

  auto radius_at = [&](int k) {
    const double s = static_cast<double>(k) / segments;
    return g.base_radius + s * (g.top_radius - g.base_radius);
  };
  for (int k = 0; k <= segments; ++k) {
    model.node_mass.push_back(0.0);
    model.node_inertia_axial.push_back(0.0);
    model.node_inertia_transverse.push_back(0.0);
    model.node_radius.push_back(radius_at(k));
    model.node_initial_position.push_back(g.start + axis * (static_cast<double>(k) / segments));
    model.node_initial_orientation.push_back(frame);
    model.node_stem.push_back(stem_index);
  }
  const int first_bond = model.bond_count();
  for (int k = 0; k < segments; ++k) {
    const double r = 0.5 * (radius_at(k) + radius_at(k + 1));
    BondParams b = make_bond_params(material, r, l0);
    b.node_i = first + k;
    b.node_j = first + k + 1;
    // Lumped mass: half the segment to each end node, with the inertia of that half cylinder
    // (length l0/2, one end at the node) about the node: axial m r^2/2, transverse
    // m (r^2/4 + (l0/2)^2/3) = m (r^2/4 + l0^2/12).
    const double half_mass = 0.5 * material.density * std::numbers::pi * r * r * l0;
    for (NodeIndex n : {b.node_i, b.node_j}) {
      model.node_mass[n] += half_mass;
      model.node_inertia_axial[n] += half_mass * r * r / 2.0;
      model.node_inertia_transverse[n] += half_mass * (r * r / 4.0 + l0 * l0 / 12.0);
    }
    model.bonds.push_back(b);
  }
  // Viscous coefficients c = 2 gamma sqrt(k m*), with the reduced mass (normal, shear) or reduced
  // inertia (twist: axial inertias; bending: transverse inertias) of the two nodes.
  auto reduced = [](double a, double b) { return a * b / (a + b); };
  for (int k = first_bond; k < model.bond_count(); ++k) {
    BondParams& b = model.bonds[k];
    const double m_red = reduced(model.node_mass[b.node_i], model.node_mass[b.node_j]);
    const double ia_red = reduced(model.node_inertia_axial[b.node_i], model.node_inertia_axial[b.node_j]);
    const double it_red = reduced(model.node_inertia_transverse[b.node_i],
                                  model.node_inertia_transverse[b.node_j]);
    b.c_normal = 2.0 * material.damping_normal * std::sqrt(b.k_normal * m_red);
    b.c_shear = 2.0 * material.damping_shear * std::sqrt(b.k_shear * m_red);
    b.c_twist = 2.0 * material.damping_twist * std::sqrt(b.k_twist * ia_red);
    b.c_bending = 2.0 * material.damping_bending * std::sqrt(b.bending.k_elast * it_red);
  }
  if (material.damping_normal > 0 || material.damping_shear > 0 || material.damping_twist > 0 ||
      material.damping_bending > 0)
    model.has_bond_damping = true;

  for (int n = first; n < model.node_count(); ++n) {
    model.node_inv_mass.push_back(1.0 / model.node_mass[n]);
    model.node_inv_inertia_axial.push_back(1.0 / model.node_inertia_axial[n]);
    model.node_inv_inertia_transverse.push_back(1.0 / model.node_inertia_transverse[n]);
  }

  StemInfo info;
  info.name = name;
  info.first_node = first;
  info.node_count = segments + 1;
  info.first_bond = first_bond;
  info.bond_count = segments;
  info.length = length;
  info.material = material;
  model.stems.push_back(info);
  return stem_index;
}

}  // namespace stemdem
