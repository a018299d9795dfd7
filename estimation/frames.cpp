#include "estimation/frames.hpp"

#include <Eigen/Geometry>  // cross(): declared by Eigen/Core, defined here

#include <algorithm>
#include <cmath>
#include <limits>

namespace palpa::estimation {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

Eigen::Matrix3d sensor_to_grasp_rotation(int finger) {
  return finger == 1 ? Eigen::Matrix3d::Identity()
                     : Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal().toDenseMatrix();
}

Wrench finger_to_grasp(const Wrench& w, int finger, double d_f) {
  const Eigen::Matrix3d r = sensor_to_grasp_rotation(finger);
  const Eigen::Vector3d p(0.0, 0.0, finger == 1 ? -d_f / 2.0 : d_f / 2.0);
  const Eigen::Vector3d f = r * w.head<3>();
  Wrench out;
  out.head<3>() = f;
  out.tail<3>() = r * w.tail<3>() + p.cross(f);
  return out;
}

Wrench grasp_wrench(const Wrench& f1, const Wrench& f2, double d_f) {
  return finger_to_grasp(f1, 1, d_f) + finger_to_grasp(f2, 2, d_f);
}

Eigen::Vector3d gravity_in_grasp(const Eigen::Matrix3d& rotation_base_grasp) {
  return rotation_base_grasp.transpose() * Eigen::Vector3d(0.0, 0.0, -kGravity);
}

Wrench SensorCorrection::apply(const Wrench& w, int finger) const {
  const auto i = static_cast<std::size_t>(finger - 1);
  Wrench out = w - offset[i];
  out(0) -= crosstalk[i](0) * out(2);
  out(1) -= crosstalk[i](1) * out(2);
  return out;
}

double grip_force(const Sample& s, const SensorCorrection& correction) {
  return -0.5 * ((s.f1(2) - correction.offset[0](2)) + (s.f2(2) - correction.offset[1](2)));
}

Result<SensorCorrection> free_air_tare(const Trace& trace) {
  if (trace.samples.empty()) {
    return fail("no samples: no free-air tare");
  }
  const Phase first = trace.samples.front().phase;
  if (first != Phase::kContact && first != Phase::kPadCalibration) {
    return fail(std::string("the trace starts with phase ") + to_string(first) +
                ", not with a free-air approach (contact or pad_calibration): no tare");
  }
  // Samples of the first phase up to the contact event.
  std::size_t end = 0;
  while (end < trace.samples.size() && trace.samples[end].phase == first) {
    ++end;
  }
  std::optional<double> contact_width;
  for (const Event& e : trace.events) {
    if (e.kind == EventKind::kContact) {
      end = std::min(end, e.sample_index);
      contact_width = e.width;
      if (!contact_width && e.sample_index > 0 && e.sample_index <= trace.samples.size()) {
        contact_width = trace.samples[e.sample_index - 1].width;
      }
      break;
    }
  }
  // The pads already touch a little before any detector fires: keep only the samples at least
  // 0.5 mm wider than the contact width, else the first third of the approach.
  std::size_t count = 0;
  std::array<Wrench, 2> sum{Wrench::Zero(), Wrench::Zero()};
  const std::size_t fallback_end = std::max<std::size_t>(1, end / 3);
  for (std::size_t i = 0; i < end; ++i) {
    const Sample& s = trace.samples[i];
    const bool free_air = contact_width ? s.width > *contact_width + 0.5e-3 : i < fallback_end;
    if (free_air) {
      sum[0] += s.f1;
      sum[1] += s.f2;
      ++count;
    }
  }
  if (count < 5) {
    return fail("fewer than 5 free-air samples before contact: no tare");
  }
  SensorCorrection c;
  c.offset[0] = sum[0] / static_cast<double>(count);
  c.offset[1] = sum[1] / static_cast<double>(count);
  c.tare_samples = count;
  return c;
}

bool calibrate_crosstalk(const Trace& trace, SensorCorrection& correction, double min_span) {
  // Per finger: regress tared Fx and Fy on tared Fz with an intercept (which absorbs drift).
  for (int finger = 1; finger <= 2; ++finger) {
    const auto fi = static_cast<std::size_t>(finger - 1);
    double n = 0, sz = 0, szz = 0, sx = 0, sy = 0, sxz = 0, syz = 0;
    double zmin = std::numeric_limits<double>::infinity(),
           zmax = -std::numeric_limits<double>::infinity();
    for (const Sample& s : trace.samples) {
      if (s.phase != Phase::kSqueeze && s.phase != Phase::kPadCalibration) {
        continue;
      }
      const Wrench w = (finger == 1 ? s.f1 : s.f2) - correction.offset[fi];
      n += 1;
      sz += w(2);
      szz += w(2) * w(2);
      sx += w(0);
      sy += w(1);
      sxz += w(0) * w(2);
      syz += w(1) * w(2);
      zmin = std::min(zmin, w(2));
      zmax = std::max(zmax, w(2));
    }
    const double det = n * szz - sz * sz;
    if (n < 10 || zmax - zmin < min_span || det <= 0.0) {
      correction.crosstalk = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
      correction.crosstalk_samples = 0;
      return false;
    }
    correction.crosstalk[fi] =
        Eigen::Vector2d((n * sxz - sz * sx) / det, (n * syz - sz * sy) / det);
    correction.crosstalk_samples = static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace palpa::estimation
