// What the WSG 50 emulator moves: the fingers. The emulator speaks the protocol and asks this model
// where the fingers are; the kinematic model here is replaced by the simulated world's contact
// physics later (same interface). SI units throughout: m, m/s, m/s², N, s.
#pragma once

#include <optional>

namespace palpa::sim {

enum class MotionKind { kHoming, kPosition, kGrasp, kRelease, kVelocity };

struct MotionGoal {
  MotionKind kind = MotionKind::kPosition;
  double width = 0;         // target opening width (kVelocity: unused)
  double speed = 0;         // magnitude; kVelocity: signed, positive opens
  double acceleration = 0;  // magnitude
  double force_limit = 0;  // grasping force limit; also the force at which a move counts as blocked
};

enum class MotionOutcome {
  kIdle,  // nothing commanded since the last outcome was taken
  kRunning,
  kReached,  // target width reached
  kBlocked,  // a position or velocity motion stopped against an obstacle (force limit reached)
  kGripped,  // a grasp reached the force limit on a part: holding
  kNoPart,   // a grasp closed past the nominal width without meeting a part
};

struct FingerReading {
  double width = 0;
  double speed = 0;  // signed, positive opens
  double force = 0;  // grasping force, ≥ 0
};

class FingerModel {
 public:
  virtual ~FingerModel() = default;
  virtual void start(const MotionGoal& goal) = 0;
  // Stops at once (stop, FAST STOP); a grip in progress keeps its force.
  virtual void halt() = 0;
  virtual void advance(double dt) = 0;
  virtual FingerReading reading() const = 0;
  virtual MotionOutcome outcome() const = 0;
  virtual double stroke() const = 0;
};

struct KinematicFingerConfig {
  double stroke = 0.110;  // WSG 50-110 (§1.7 system limits)
  double initial_width = 0.055;
  double no_part_margin = 0.010;  // a grasp gives up this far below its nominal width
  // An optional part between the fingers: contact at `part_width`, force = stiffness × squeeze.
  std::optional<double> part_width;
  double part_stiffness = 20000.0;  // N/m
};

// Trapezoidal speed profile within the stroke, and a linear spring for the part when one is set.
class KinematicFingerModel final : public FingerModel {
 public:
  explicit KinematicFingerModel(KinematicFingerConfig config = {});

  void start(const MotionGoal& goal) override;
  void halt() override;
  void advance(double dt) override;
  FingerReading reading() const override;
  MotionOutcome outcome() const override { return outcome_; }
  double stroke() const override { return config_.stroke; }

  void set_part(std::optional<double> part_width) { config_.part_width = part_width; }

 private:
  void step(double dt);
  double contact_force(double width) const;

  KinematicFingerConfig config_;
  MotionGoal goal_;
  double width_;
  double speed_ = 0;
  double held_force_ = 0;
  MotionOutcome outcome_ = MotionOutcome::kIdle;
};

}  // namespace palpa::sim
