// The scenario's `hand` block: how the robot's hand is simulated (scenarios/README.md,
// docs/simulator.md "The hand in Bullet").
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "refshape/io/number_text.h"
#include "refshape/io/range.h"

namespace refshape::sim {

// How the rigid parts (every link on a fixed joint: the frozen hand) are simulated by Bullet.
// kLumped: merged into the body they are fixed to (one Bullet body for the flange and the rigid
// hand, the sensor links too, as contact links with their own material and reading: plant_config.h
// contact_links); kPerLink: one Bullet fixed link each (the
// reference: both give the same motion, tests/sim/simulation_test.cc).
enum class RigidParts { kLumped, kPerLink };

inline constexpr std::array<std::pair<RigidParts, std::string_view>, 2> kRigidPartsNames{{
    {RigidParts::kLumped, "lumped"},
    {RigidParts::kPerLink, "per_link"},
}};

// The finger joints (the profile's frozen_joints). kFrozen: fixed at the profile's posture.
// kCompliant: each held at that posture by its own position loop in the plant,
// tau = K (q_posture - q) - D q', clamped to the joint's effort limit (docs/models.md "Compliant
// fingers": K and D are estimates, the default stays frozen); <mimic> followers (J1 = J2) follow
// their leader. The arm controller's model lumps the hand either way.
enum class FingerMode { kFrozen, kCompliant };

inline constexpr std::array<std::pair<FingerMode, std::string_view>, 2> kFingerModeNames{{
    {FingerMode::kFrozen, "frozen"},
    {FingerMode::kCompliant, "compliant"},
}};

struct HandConfig {
  RigidParts rigid = RigidParts::kLumped;
  FingerMode fingers = FingerMode::kFrozen;
  double finger_stiffness = 10.0;  // K per finger joint [N m/rad] (L: 2 N m effort at ~0.2 rad)
  double finger_damping = 0.002;   // D per finger joint [N m s/rad] (L)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("rigid", &rigid, kRigidPartsNames);
    a->Visit("fingers", &fingers, kFingerModeNames);
    a->Visit("finger_stiffness", &finger_stiffness, io::Range::OpenClosed(0.0, 1e4, "N*m/rad"));
    a->Visit("finger_damping", &finger_damping, io::Range::Closed(0.0, 100.0, "N*m*s/rad"));
  }
};

}  // namespace refshape::sim
