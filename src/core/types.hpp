#pragma once
// Basic numeric types of stemdem. Everything is SI: m, kg, s, N, Pa, N·m, rad.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace stemdem {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Ids are indices into the flat arrays of a Model/State (Box2D style).
using NodeIndex = std::int32_t;
using BondIndex = std::int32_t;
using StemIndex = std::int32_t;

// Degrees of freedom of a node, in the world frame.
enum class Dof : std::uint8_t { X = 0, Y = 1, Z = 2, RX = 3, RY = 4, RZ = 5 };
inline constexpr int kDofCount = 6;
inline constexpr const char* kDofNames[kDofCount] = {"x", "y", "z", "rx", "ry", "rz"};

}  // namespace stemdem
