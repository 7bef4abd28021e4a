#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"
#include "control/wire_model.hpp"
#include "tools/placement/samples.hpp"

// Which node detects the person in which sample, and the static danger field there (paper eq. 9).
namespace cellguard::placement {

class DetectionMatrix {
 public:
  DetectionMatrix() = default;
  DetectionMatrix(int nodes, int samples);

  int nodes() const { return nodes_; }
  int samples() const { return samples_; }
  int words() const { return words_; }

  bool detects(int node, int sample) const { return (bits_[index(node, sample / 64)] >> (sample % 64)) & 1u; }
  // Bit s of word s / 64: the node detects sample s. Bits past samples() are 0.
  std::span<const std::uint64_t> row(int node) const {
    return {bits_.data() + static_cast<std::size_t>(node) * static_cast<std::size_t>(words_),
            static_cast<std::size_t>(words_)};
  }
  // Q_i of eq. (9): the static field at the point the node detects, 0 when it does not detect.
  double hit_field(int node, int sample) const {
    return hit_field_[static_cast<std::size_t>(node) * static_cast<std::size_t>(samples_) +
                      static_cast<std::size_t>(sample)];
  }
  // max_j SDF(q, r_j) over the person's surface (eq. 12).
  double max_field(int sample) const { return max_field_[static_cast<std::size_t>(sample)]; }

  // Records a detection of `sample` by `node` with the field at the detected point.
  void set_detection(int node, int sample, double field);
  void set_max_field(int sample, double field) { max_field_[static_cast<std::size_t>(sample)] = field; }

 private:
  std::size_t index(int node, int word) const {
    return static_cast<std::size_t>(node) * static_cast<std::size_t>(words_) + static_cast<std::size_t>(word);
  }

  int nodes_ = 0;
  int samples_ = 0;
  int words_ = 0;
  std::vector<std::uint64_t> bits_;
  std::vector<float> hit_field_;
  std::vector<double> max_field_;
};

// A requested thread count of the placement's parallel work (the matrix, the solver): itself, or one per
// core for 0.
int resolved_threads(int requested) noexcept;

struct DetectionSettings {
  double range_m = 0.80;  // a person farther along the beam is not detected (detection.max_range)
  // A close-approach sample (Sample::close) is detected only where the beam meets the person at most this
  // far from the robot's surface (PersonRegion::close_seen_within_m).
  double close_seen_within_m = 0.45;
  int threads = 0;  // 0: every core
  // Called now and then with (samples done, samples); from any thread, never concurrently.
  std::function<void(int, int)> progress;
};

// A node detects a sample when its beam meets the person within range before it meets the robot (all but
// the capsules the spot sits on), for a close approach also near enough to the robot's surface. The result
// does not depend on the number of threads.
DetectionMatrix compute_detection_matrix(const control::RobotModel& robot, const control::WireModel& wire,
                                         std::span<const control::Spot> nodes,
                                         std::span<const Sample> samples, const DetectionSettings& settings);

}  // namespace cellguard::placement
