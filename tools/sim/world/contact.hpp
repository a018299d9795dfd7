// Normal contact between the two fingers and the object: the pair of pads and the object in series
// (physics.md §3.2, §3.3). The sensor origins are fixed to the fingers, so d_f = width + d_offset
// follows the gripper alone; the pads' surfaces touch the object when d_f equals its width.
#pragma once

#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {

class ContactModel {
 public:
  ContactModel(const PadSpec& pad, const StiffnessSpec& object, double object_width,
               double d_offset);

  // Gripper width at which the pads first touch the object.
  double contact_width() const { return object_width_ - d_offset_; }

  // Closing displacement beyond contact taken up at grip force f: Δ = (f/k_pad)^(1/n_pad) +
  // δ_obj(f).
  double pad_compression(double force) const;
  double object_compression(double force) const;
  double closure(double force) const { return pad_compression(force) + object_compression(force); }

  // Grip force at a gripper width (0 before contact), and its inverse (contact_width for f <= 0).
  double force_at_width(double width) const;
  double width_at_force(double force) const;

 private:
  PadSpec pad_;
  StiffnessSpec object_;
  double object_width_;
  double d_offset_;
};

}  // namespace palpa::sim
