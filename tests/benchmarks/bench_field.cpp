// Kinematics with all Jacobians against orocos KDL, and the danger field at 20 points against a naive
// sampled integral and against the floor of its exact terms. Prints the medians and their ratios, measured
// in the same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <map>
#include <random>
#include <string>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/wire_model.hpp"
#include "daemon/config/cell_config.hpp"

namespace {

using namespace cellguard;
using control::JointVector;
using control::Vector3;

const config::CellConfig& cell_config() {
  static const config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  return config;
}

KDL::Frame to_kdl(const control::Transform& t) {
  const auto& r = t.linear();
  return KDL::Frame(
      KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
      KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

// The same robot as a KDL chain: one segment per joint (rotating about its axis through the joint origin,
// tip at the child frame), then the tool and the TCP as fixed segments.
KDL::Chain kdl_chain(const control::RobotModel& model) {
  KDL::Chain chain;
  for (const control::JointModel& j : model.joints) {
    const KDL::Frame origin = to_kdl(j.origin);
    const Vector3 axis = j.origin.linear() * j.axis;
    chain.addSegment(KDL::Segment(
        KDL::Joint(j.name, origin.p, KDL::Vector(axis.x(), axis.y(), axis.z()), KDL::Joint::RotAxis),
        origin));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(model.flange_to_tool)));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(model.tool_to_tcp)));
  return chain;
}

JointVector sample_q() {
  JointVector q;
  q << 0.3, 0.4, -0.5, 0.7, 0.9, -0.2;
  return q;
}
JointVector sample_qd() {
  JointVector qd;
  qd << 0.8, -0.5, 0.6, 1.0, -1.2, 2.0;
  return qd;
}

void BM_Kinematics_Cellguard(benchmark::State& state) {
  const control::RobotModel& model = cell_config().cell.robot;
  control::KinematicsData data;
  std::array<control::Jacobian, control::kNumFrames> jacobians;
  JointVector q = sample_q();
  const JointVector qd = sample_qd();
  for (auto _ : state) {
    q[0] += 1e-9;  // defeat hoisting
    control::update_kinematics(model, q, qd, data);
    for (int f = 0; f < control::kNumFrames; ++f) jacobians[f] = control::frame_jacobian(data, f);
    benchmark::DoNotOptimize(jacobians);
  }
}

void BM_Kinematics_KDL(benchmark::State& state) {
  const KDL::Chain chain = kdl_chain(cell_config().cell.robot);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray q(6);
  const JointVector qv = sample_q();
  for (int j = 0; j < 6; ++j) q(j) = qv[j];
  std::vector<KDL::Frame> frames(chain.getNrOfSegments());
  std::vector<KDL::Jacobian> jacobians(chain.getNrOfSegments(), KDL::Jacobian(6));
  for (auto _ : state) {
    q(0) += 1e-9;
    fk.JntToCart(q, frames);
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s)
      jac.JntToJac(q, jacobians[s], static_cast<int>(s) + 1);
    benchmark::DoNotOptimize(frames.data());
    benchmark::DoNotOptimize(jacobians.data());
  }
}

// 20 points like the detections of a person 0.2-0.8 m from the arm.
struct FieldCase {
  control::WireSegments segments;
  std::array<Vector3, 20> points;
};

const FieldCase& field_case() {
  static const FieldCase c = [] {
    FieldCase fc;
    const config::CellConfig& config = cell_config();
    control::KinematicsData data;
    control::update_kinematics(config.cell.robot, sample_q(), sample_qd(), data);
    control::update_wire_segments(config.cell.wire, data, fc.segments);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < fc.points.size(); ++i) {
      const control::Spot& spot = config.cell.spots.spots[i];
      fc.points[i] = control::reconstruct_point(data, spot, 0.2 + 0.6 * u(rng));
    }
    return fc;
  }();
  return c;
}

// One cycle's field as the detection evaluates it: the segments prepared once, then the 20 points.
double cycle_field(std::span<const control::FieldSegment> segments, const std::array<Vector3, 20>& points) {
  std::array<control::PreparedSegment, control::kMaxWireSegments> prepared;
  for (std::size_t s = 0; s < segments.size(); ++s) prepared[s] = control::prepare_segment(segments[s]);
  const std::span<const control::PreparedSegment> view(prepared.data(), segments.size());
  double total = 0.0;
  for (const Vector3& p : points) {
    const control::FieldSample f = control::danger_field(view, p);
    total += f.cdf + f.gradient.x();
  }
  return total;
}

void BM_Field20_Cellguard(benchmark::State& state) {
  const FieldCase& c = field_case();
  for (auto _ : state) benchmark::DoNotOptimize(cycle_field(c.segments.view(), c.points));
}

// The floor of the exact terms: the same segments and points with the robot at rest, so that the field is
// its closed forms alone (static part and the directional terms; no speed integral).
void BM_Field20_ExactTerms(benchmark::State& state) {
  const FieldCase& c = field_case();
  control::WireSegments at_rest = c.segments;
  for (control::FieldSegment& s : at_rest.segment) s.v0 = s.v1 = Vector3::Zero();
  for (auto _ : state) benchmark::DoNotOptimize(cycle_field(at_rest.view(), c.points));
}

// The obvious alternative: the midpoint rule with n samples per segment, for the CDF and its gradient.
control::FieldSample sampled_field(std::span<const control::FieldSegment> segments, const Vector3& point,
                                   int n) {
  control::FieldSample out;
  for (const control::FieldSegment& s : segments) {
    for (int k = 0; k < n; ++k) {
      const double l = (k + 0.5) / n;
      const Vector3 p = point - (s.p0 + l * (s.p1 - s.p0));
      const Vector3 v = s.v0 + l * (s.v1 - s.v0);
      const double r = p.norm();
      const double r2 = r * r;
      const double speed = v.norm();
      const double vp = v.dot(p);
      out.static_part += 1.0 / (r * n);
      out.kinetic_part += (speed / r2 + vp / (r2 * r)) / n;
      out.gradient +=
          (-p / (r2 * r) - 2.0 * speed * p / (r2 * r2) + v / (r2 * r) - 3.0 * vp * p / (r2 * r2 * r)) / n;
    }
  }
  out.cdf = out.static_part + out.kinetic_part;
  return out;
}

void BM_Field20_Sampled(benchmark::State& state) {
  const FieldCase& c = field_case();
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    double total = 0.0;
    for (const Vector3& p : c.points) {
      const control::FieldSample f = sampled_field(c.segments.view(), p, n);
      total += f.cdf + f.gradient.x();
    }
    benchmark::DoNotOptimize(total);
  }
  double worst = 0.0;
  for (const Vector3& p : c.points) {
    const double exact = control::danger_field(c.segments.view(), p).cdf;
    worst = std::max(worst, std::abs(sampled_field(c.segments.view(), p, n).cdf - exact) / exact);
  }
  state.counters["max_rel_error"] = worst;
}

BENCHMARK(BM_Kinematics_Cellguard)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_Kinematics_KDL)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_Field20_Cellguard)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_Field20_ExactTerms)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_Field20_Sampled)->Arg(64)->Arg(1024)->Repetitions(5)->ReportAggregatesOnly(true);

// Keeps the medians to print the ratios after the run.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.aggregate_name == "median")
        medians_[run.run_name.function_name + (run.run_name.args.empty() ? "" : "/" + run.run_name.args)] =
            run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double median(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> medians_;
};

// Both kinematics implementations must agree, or the comparison means nothing.
bool kdl_agrees() {
  const control::RobotModel& model = cell_config().cell.robot;
  const KDL::Chain chain = kdl_chain(model);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray q(6);
  const JointVector qv = sample_q();
  for (int j = 0; j < 6; ++j) q(j) = qv[j];
  control::KinematicsData data;
  control::update_kinematics(model, qv, JointVector::Zero(), data);
  for (int f = 1; f < control::kNumFrames; ++f) {
    KDL::Frame frame;
    KDL::Jacobian jacobian(6);
    fk.JntToCart(q, frame, f);
    jac.JntToJac(q, jacobian, f);
    const control::Jacobian ours = control::frame_jacobian(data, f);
    for (int r = 0; r < 3; ++r) {
      if (std::abs(frame.p(r) - data.frame[f].translation()[r]) > 1e-12) return false;
    }
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        if (std::abs(jacobian(r, c) - ours(r, c)) > 1e-12) return false;
      }
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (!kdl_agrees()) {
    std::fprintf(stderr, "bench_field: KDL and cellguard kinematics disagree; not comparing\n");
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ours_kin = reporter.median("BM_Kinematics_Cellguard");
  const double kdl_kin = reporter.median("BM_Kinematics_KDL");
  const double ours_field = reporter.median("BM_Field20_Cellguard");
  const double sampled64 = reporter.median("BM_Field20_Sampled/64");
  const double sampled1024 = reporter.median("BM_Field20_Sampled/1024");
  const double exact_terms = reporter.median("BM_Field20_ExactTerms");
  std::printf(
      "\nmedians (ns): kinematics+9 Jacobians %.0f (KDL %.0f), field 20 points %.0f (sampled 64: %.0f, 1024: "
      "%.0f)\n",
      ours_kin, kdl_kin, ours_field, sampled64, sampled1024);
  if (ours_kin > 0 && kdl_kin > 0)
    std::printf("ratio KDL / cellguard kinematics: %.2f\n", kdl_kin / ours_kin);
  if (ours_field > 0 && sampled64 > 0) {
    std::printf("ratio sampled(64) / cellguard field: %.2f, sampled(1024) / cellguard: %.2f\n",
                sampled64 / ours_field, sampled1024 / ours_field);
  }
  if (ours_field > 0 && exact_terms > 0) {
    std::printf("exact-terms floor (closed forms alone, robot at rest): %.1f us; cellguard / floor: %.2f\n",
                exact_terms / 1000.0, ours_field / exact_terms);
  }
  if (ours_field > 0)
    std::printf("field for 20 points: %.1f us median (target <= 12 us)\n", ours_field / 1000.0);
  benchmark::Shutdown();
  return 0;
}
