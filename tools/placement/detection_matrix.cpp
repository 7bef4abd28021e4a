#include "tools/placement/detection_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "control/beam_model.hpp"
#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/point_filters.hpp"
#include "control/ray_cast.hpp"

namespace cellguard::placement {

using control::Vector3;

DetectionMatrix::DetectionMatrix(int nodes, int samples)
    : nodes_(nodes),
      samples_(samples),
      words_((samples + 63) / 64),
      bits_(static_cast<std::size_t>(nodes) * static_cast<std::size_t>(words_), 0),
      hit_field_(static_cast<std::size_t>(nodes) * static_cast<std::size_t>(samples), 0.0f),
      max_field_(static_cast<std::size_t>(samples), 0.0) {}

void DetectionMatrix::set_detection(int node, int sample, double field) {
  bits_[index(node, sample / 64)] |= std::uint64_t{1} << (sample % 64);
  hit_field_[static_cast<std::size_t>(node) * static_cast<std::size_t>(samples_) +
             static_cast<std::size_t>(sample)] = static_cast<float>(field);
}

namespace {

// Samples go to threads in blocks of one bit word, so that no two threads write the same word.
constexpr int kBlock = 64;

// Points on each body capsule where the maximum of the static field over the person is sought: rings along
// the axis plus both poles.
constexpr int kSurfaceRings = 5;
constexpr int kSurfaceAround = 8;

double static_field(std::span<const control::FieldSegment> segments, const Vector3& point) {
  return control::danger_field(segments, point).static_part;
}

double max_field_on_person(std::span<const control::FieldSegment> segments,
                           const simcell::PersonCapsules& person) {
  double best = 0.0;
  for (const simcell::CapsuleShape& body : person) {
    const Vector3 axis = body.b - body.a;
    const double length = axis.norm();
    const Vector3 u = length > 1e-9 ? Vector3(axis / length) : Vector3::UnitZ();
    const Vector3 e1 =
        (std::abs(u.z()) < 0.9 ? u.cross(Vector3::UnitZ()) : u.cross(Vector3::UnitX())).normalized();
    const Vector3 e2 = u.cross(e1);
    best = std::max(best, static_field(segments, body.a - body.radius * u));
    best = std::max(best, static_field(segments, body.b + body.radius * u));
    for (int k = 0; k < kSurfaceRings; ++k) {
      const Vector3 centre = body.a + axis * (static_cast<double>(k) / (kSurfaceRings - 1));
      for (int j = 0; j < kSurfaceAround; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / kSurfaceAround;
        best = std::max(
            best, static_field(segments, centre + body.radius * (std::cos(phi) * e1 + std::sin(phi) * e2)));
      }
    }
  }
  return best;
}

struct NodeGeometry {
  control::Spot spot;
  std::uint32_t host = 0;
};

void evaluate_sample(const control::RobotModel& robot, const control::WireModel& wire,
                     std::span<const NodeGeometry> nodes, const Sample& sample, int s,
                     const DetectionSettings& settings, DetectionMatrix& out) {
  const double range_m = settings.range_m;
  control::KinematicsData data;
  control::update_kinematics(robot, sample.q, control::JointVector::Zero(), data);
  control::RobotEnvelope envelope;
  control::place_envelope(robot, data, envelope);
  control::WireSegments segments;
  control::update_wire_segments(wire, data, segments);
  simcell::PersonCapsules person;
  simcell::person_capsules(sample.dimensions, sample.pose, person);

  double max_field = max_field_on_person(segments.view(), person);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const control::Ray ray{control::spot_origin(data, nodes[n].spot),
                           control::spot_direction(data, nodes[n].spot)};
    double person_t = control::kNoHit;
    for (const simcell::CapsuleShape& body : person) {
      person_t = std::min(person_t, control::ray_capsule(ray, body.a, body.b, body.radius));
    }
    if (!(person_t <= range_m)) continue;
    bool shadowed = false;
    for (int c = 0; c < envelope.count && !shadowed; ++c) {
      if ((nodes[n].host >> c) & 1u) continue;
      shadowed = control::ray_capsule(ray, envelope.a[c], envelope.b[c], envelope.radius[c]) < person_t;
    }
    if (shadowed) continue;
    const Vector3 hit = ray.origin + person_t * ray.direction;
    if (sample.close && !control::on_robot(robot, data, hit, settings.close_seen_within_m)) continue;
    const double field = static_field(segments.view(), hit);
    out.set_detection(static_cast<int>(n), s, field);
    max_field = std::max(max_field, field);  // the sampled surface may miss the detected point's peak
  }
  out.set_max_field(s, max_field);
}

}  // namespace

int resolved_threads(int requested) noexcept {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

DetectionMatrix compute_detection_matrix(const control::RobotModel& robot, const control::WireModel& wire,
                                         std::span<const control::Spot> nodes,
                                         std::span<const Sample> samples, const DetectionSettings& settings) {
  const int sample_count = static_cast<int>(samples.size());
  DetectionMatrix matrix(static_cast<int>(nodes.size()), sample_count);
  std::vector<NodeGeometry> geometry;
  geometry.reserve(nodes.size());
  for (const control::Spot& spot : nodes) geometry.push_back({spot, control::host_capsules(robot, spot)});

  const int blocks = (sample_count + kBlock - 1) / kBlock;
  const int threads = std::max(1, std::min(blocks, resolved_threads(settings.threads)));
  std::atomic<int> next_block{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  const auto work = [&] {
    for (int block = next_block++; block < blocks; block = next_block++) {
      const int end = std::min(sample_count, (block + 1) * kBlock);
      for (int s = block * kBlock; s < end; ++s) {
        evaluate_sample(robot, wire, geometry, samples[static_cast<std::size_t>(s)], s, settings, matrix);
      }
      const int finished = done += end - block * kBlock;
      if (settings.progress) {
        const std::lock_guard lock(progress_mutex);
        settings.progress(finished, sample_count);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& thread : pool) thread.join();
  return matrix;
}

}  // namespace cellguard::placement
