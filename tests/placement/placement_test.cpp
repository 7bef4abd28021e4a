// The placement optimiser: solvers against brute force on small instances, the bounds between them, the
// paper's separable cost, the geometry of nodes and detections, and determinism for a seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include "control/beam_model.hpp"
#include "control/kinematics.hpp"
#include "control/point_filters.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "tools/placement/candidate_nodes.hpp"
#include "tools/placement/detection_matrix.hpp"
#include "tools/placement/placement_setup.hpp"
#include "tools/placement/report.hpp"
#include "tools/placement/samples.hpp"
#include "tools/placement/selection.hpp"

namespace cellguard::placement {
namespace {

std::string source_path(const std::string& relative) {
  return std::string(CELLGUARD_SOURCE_DIR) + "/" + relative;
}

const config::CellConfig& cell() {
  static const config::CellConfig config = config::load_cell_config(source_path("config/cellguard.yaml"));
  return config;
}

const PlacementSetup& setup() {
  static const PlacementSetup loaded = load_placement_setup(source_path("config/placement/irb140.yaml"));
  return loaded;
}

// A random instance: each node detects each sample with its own probability, fields in (0, max].
DetectionMatrix random_matrix(int nodes, int samples, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  const auto unit = [&] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  DetectionMatrix matrix(nodes, samples);
  std::vector<double> density(static_cast<std::size_t>(nodes));
  for (double& d : density) d = 0.05 + 0.3 * unit();
  for (int s = 0; s < samples; ++s) {
    const double max_field = 1.0 + unit();
    matrix.set_max_field(s, max_field);
    for (int n = 0; n < nodes; ++n) {
      if (unit() < density[static_cast<std::size_t>(n)])
        matrix.set_detection(n, s, max_field * (0.1 + 0.9 * unit()));
    }
  }
  return matrix;
}

// Every subset of `size` nodes, each passed to `visit`.
template <typename Visit>
void for_each_subset(int nodes, int size, Visit visit) {
  std::vector<int> subset(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i) subset[static_cast<std::size_t>(i)] = i;
  while (true) {
    visit(subset);
    int i = size - 1;
    while (i >= 0 && subset[static_cast<std::size_t>(i)] == nodes - size + i) --i;
    if (i < 0) return;
    ++subset[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < size; ++j)
      subset[static_cast<std::size_t>(j)] = subset[static_cast<std::size_t>(j - 1)] + 1;
  }
}

int brute_force_coverage(const DetectionMatrix& matrix, int spots) {
  int best = 0;
  for_each_subset(matrix.nodes(), spots,
                  [&](const std::vector<int>& s) { best = std::max(best, covered_samples(matrix, s)); });
  return best;
}

TEST(PlacementSolvers, IlpMatchesBruteForceAndLiesBetweenGreedyAndItsBound) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const DetectionMatrix matrix = random_matrix(12, 150, seed);
    for (const int spots : {2, 3, 4}) {
      for (const int threads : {1, 2}) {
        const Selection greedy = greedy_coverage(matrix, spots);
        const Selection ilp = ilp_coverage(matrix, spots, greedy, {30.0, threads});
        const int optimum = brute_force_coverage(matrix, spots);
        SCOPED_TRACE("seed " + std::to_string(seed) + ", spots " + std::to_string(spots) + ", threads " +
                     std::to_string(threads));
        EXPECT_EQ(static_cast<int>(greedy.nodes.size()), spots);
        EXPECT_EQ(static_cast<int>(ilp.nodes.size()), spots);
        EXPECT_EQ(ilp.objective, optimum);
        EXPECT_TRUE(ilp.proven_optimal);
        EXPECT_DOUBLE_EQ(ilp.gap, 0.0);
        EXPECT_GE(ilp.objective, greedy.objective);
        EXPECT_LE(ilp.objective, greedy.bound);
        EXPECT_LE(greedy.objective, greedy.bound);
        // The classic guarantee of greedy on a coverage function.
        EXPECT_GE(greedy.objective, (1.0 - 1.0 / std::exp(1.0)) * optimum);
      }
    }
  }
}

TEST(PlacementSolvers, ParallelIlpGivesTheSameSelectionEveryRun) {
  // Large enough that CBC branches (greedy is not optimal here), small enough to prove in a fraction of a
  // second. Deterministic mode: the threads' timing must not change the nodes chosen.
  const DetectionMatrix matrix = random_matrix(30, 400, 11);
  const Selection greedy = greedy_coverage(matrix, 5);
  const Selection serial = ilp_coverage(matrix, 5, greedy, {30.0, 1});
  const Selection first = ilp_coverage(matrix, 5, greedy, {30.0, 2});
  ASSERT_TRUE(serial.proven_optimal);
  ASSERT_TRUE(first.proven_optimal);
  // The instance needs the search: greedy misses the optimum.
  EXPECT_GT(serial.objective, greedy.objective);
  EXPECT_EQ(first.objective, serial.objective);
  for (int run = 0; run < 3; ++run) {
    EXPECT_EQ(ilp_coverage(matrix, 5, greedy, {30.0, 2}).nodes, first.nodes) << "run " << run;
  }
}

TEST(PlacementSolvers, GreedyIsExactWhereItCannotGoWrong) {
  // Disjoint rows: greedy takes the largest ones and its bound is tight.
  DetectionMatrix matrix(5, 100);
  int sample = 0;
  for (int n = 0; n < 5; ++n) {
    for (int k = 0; k < 5 + 3 * n; ++k) matrix.set_detection(n, sample++, 1.0);
  }
  const Selection greedy = greedy_coverage(matrix, 2);
  EXPECT_EQ(greedy.nodes, (std::vector<int>{3, 4}));
  EXPECT_EQ(greedy.objective, 17 + 14);
  EXPECT_EQ(greedy.bound, greedy.objective);
  EXPECT_TRUE(greedy.proven_optimal);
}

TEST(PlacementSolvers, TopNIsOptimalForThePaperCost) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const DetectionMatrix matrix = random_matrix(11, 120, seed);
    for (const int spots : {1, 3, 5}) {
      double best = std::numeric_limits<double>::infinity();
      for_each_subset(matrix.nodes(), spots,
                      [&](const std::vector<int>& s) { best = std::min(best, paper_cost(matrix, s)); });
      const Selection top = top_n_paper(matrix, spots);
      EXPECT_EQ(static_cast<int>(top.nodes.size()), spots);
      EXPECT_NEAR(top.objective, best, 1e-9 * std::abs(best));
    }
  }
}

TEST(PlacementSolvers, PaperCostIsTheSumOfEquationTwelve) {
  DetectionMatrix matrix(2, 3);
  for (int s = 0; s < 3; ++s) matrix.set_max_field(s, 2.0);
  matrix.set_detection(0, 0, 1.5);
  matrix.set_detection(1, 2, 0.5);
  // CF = sum_i sum_s (max_s - y_i Q_is) = 2 nodes * 3 samples * 2 - 1.5 (node 0 chosen).
  EXPECT_DOUBLE_EQ(paper_cost(matrix, std::vector<int>{0}), 12.0 - 1.5);
  EXPECT_DOUBLE_EQ(paper_cost(matrix, std::vector<int>{}), 12.0);
}

TEST(PlacementSolvers, MinSpotsMatchesBruteForce) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const DetectionMatrix matrix = random_matrix(10, 120, seed);
    const int all = covered_samples(matrix, std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
    const double p_thr = 0.9 * all / matrix.samples();
    const int needed = static_cast<int>(std::ceil(p_thr * matrix.samples() - 1e-9));
    int fewest = -1;
    for (int size = 1; size <= 10 && fewest < 0; ++size) {
      if (brute_force_coverage(matrix, size) >= needed) fewest = size;
    }
    const Selection selection = ilp_min_spots(matrix, p_thr, 10, {30.0, 1});
    EXPECT_EQ(static_cast<int>(selection.nodes.size()), fewest) << "seed " << seed;
    EXPECT_GE(covered_samples(matrix, selection.nodes), needed);
    EXPECT_TRUE(selection.proven_optimal);
  }
}

TEST(PlacementSolvers, MinSpotsReportsAnUnreachableThreshold) {
  const DetectionMatrix matrix = random_matrix(6, 100, 3);
  EXPECT_TRUE(ilp_min_spots(matrix, 0.99, 1, {10.0, 1}).nodes.empty());
}

TEST(PlacementStatistics, ClopperPearsonMatchesClosedForms) {
  // k = 0: the upper end solves (1 - p)^n = alpha/2; k = n: the lower end solves p^n = alpha/2.
  const auto none = clopper_pearson(0, 10);
  EXPECT_DOUBLE_EQ(none[0], 0.0);
  EXPECT_NEAR(none[1], 1.0 - std::pow(0.025, 0.1), 1e-12);
  const auto all = clopper_pearson(10, 10);
  EXPECT_NEAR(all[0], std::pow(0.025, 0.1), 1e-12);
  EXPECT_DOUBLE_EQ(all[1], 1.0);
  const auto half = clopper_pearson(5, 10);  // tabulated: 0.1871, 0.8129
  EXPECT_NEAR(half[0], 0.1871, 1e-4);
  EXPECT_NEAR(half[1], 0.8129, 1e-4);
}

TEST(PlacementNodes, TheIrb140GridHasAboutTheNodesOfThePaper) {
  const auto& robot = cell().cell.robot;
  const double range = cell().cell.detection.max_range;
  const std::vector<CandidateNode> nodes = generate_candidate_nodes(robot, setup(), range);
  // The paper's 254, plus the finer grid on the column.
  EXPECT_GE(nodes.size(), 200u);
  EXPECT_LE(nodes.size(), 350u);
  control::KinematicsData zero;
  control::update_kinematics(robot, control::JointVector::Zero(), control::JointVector::Zero(), zero);
  for (const CandidateNode& node : nodes) {
    EXPECT_GE(node.spot.frame, 1);
    const control::Vector3 origin = control::spot_origin(zero, node.spot);
    const control::Vector3 direction = control::spot_direction(zero, node.spot);
    EXPECT_NEAR(direction.norm(), 1.0, 1e-12);
    // On the surface of the host capsule (plus the standoff), looking out of it.
    for (const control::Capsule& capsule : robot.capsules) {
      if (capsule.frame != node.spot.frame) continue;
      const control::Vector3 a = zero.frame[capsule.frame] * capsule.a;
      const control::Vector3 b = zero.frame[capsule.frame] * capsule.b;
      const control::Vector3 ab = b - a;
      const double t =
          ab.squaredNorm() > 0 ? std::clamp((origin - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const control::Vector3 outward = origin - (a + t * ab);
      EXPECT_NEAR(outward.norm(), capsule.radius + setup().standoff_m, 1e-9);
      EXPECT_GT(direction.dot(outward), 0.0);
    }
  }
}

// The directions around the axis that the nodes of a region look in, in the zero pose, rounded to 1e-6 rad.
std::vector<double> azimuths(const std::vector<CandidateNode>& nodes) {
  std::vector<double> out;
  for (const CandidateNode& node : nodes) {
    const control::Vector3 d = node.spot.frame_to_spot.linear().col(2);
    out.push_back(std::round(std::atan2(d.y(), d.x()) * 1e6) / 1e6);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

TEST(PlacementNodes, AStaggeredRegionLooksInTwiceTheDirectionsWithTheSameNodes) {
  const auto& robot = cell().cell.robot;
  PlacementSetup plain;
  plain.regions.push_back({.link = "link_1", .surface = RegionSurface::kSide, .spacing_m = 0.06});
  PlacementSetup staggered = plain;
  staggered.regions[0].stagger = true;
  // A negative range drops no node, so both grids are complete.
  const std::vector<CandidateNode> a = generate_candidate_nodes(robot, plain, -1.0);
  const std::vector<CandidateNode> b = generate_candidate_nodes(robot, staggered, -1.0);
  ASSERT_EQ(a.size(), b.size());
  const std::vector<double> around = azimuths(a);
  ASSERT_GE(around.size(), 3u);
  EXPECT_EQ(azimuths(b).size(), 2 * around.size());
  // The rings stay where they were; only every other one turns, by half a step.
  const double step = 2.0 * std::numbers::pi / static_cast<double>(around.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const control::Vector3 pa = a[i].spot.frame_to_spot.translation();
    const control::Vector3 pb = b[i].spot.frame_to_spot.translation();
    EXPECT_NEAR(pa.z(), pb.z(), 1e-12);
    const control::Vector3 da = a[i].spot.frame_to_spot.linear().col(2);
    const control::Vector3 db = b[i].spot.frame_to_spot.linear().col(2);
    const double turn =
        std::remainder(std::atan2(db.y(), db.x()) - std::atan2(da.y(), da.x()), 2 * std::numbers::pi);
    EXPECT_TRUE(std::abs(turn) < 1e-9 || std::abs(std::abs(turn) - 0.5 * step) < 1e-9) << i << ' ' << turn;
  }
}

TEST(PlacementNodes, NodesWhoseBeamMeetsTheRobotInTheZeroPoseAreDropped) {
  const auto& robot = cell().cell.robot;
  const std::vector<CandidateNode> kept = generate_candidate_nodes(robot, setup(), 0.8);
  const std::vector<CandidateNode> all = generate_candidate_nodes(robot, setup(), 0.0);
  EXPECT_LT(kept.size(), all.size());
  control::KinematicsData zero;
  control::update_kinematics(robot, control::JointVector::Zero(), control::JointVector::Zero(), zero);
  control::RobotEnvelope envelope;
  control::place_envelope(robot, zero, envelope);
  for (const CandidateNode& node : kept) {
    const control::Ray ray{control::spot_origin(zero, node.spot), control::spot_direction(zero, node.spot)};
    const std::uint32_t host = control::host_capsules(robot, node.spot);
    for (int c = 0; c < envelope.count; ++c) {
      if ((host >> c) & 1u) continue;
      EXPECT_GT(control::ray_capsule(ray, envelope.a[c], envelope.b[c], envelope.radius[c]), 0.8);
    }
  }
}

// A spot on the column (link_1), 0.22 m above the floor, looking along +x at q = 0.
control::Spot forward_column_spot(const control::RobotModel& robot) {
  control::Spot spot;
  spot.frame = robot.frame_index("link_1");
  spot.frame_to_spot.translation() = control::Vector3(0.145, 0.0, 0.12);
  spot.frame_to_spot.linear() =
      Eigen::Quaterniond::FromTwoVectors(control::Vector3::UnitZ(), control::Vector3::UnitX())
          .toRotationMatrix();
  return spot;
}

// The robot at q = 0 and a person standing side-on on the x axis, `x` from the base.
Sample side_on_at(double x) {
  Sample sample;
  sample.pose.position = {x, 0.0};
  sample.pose.heading = {0.0, 1.0};
  return sample;
}

TEST(PlacementSamples, DeterministicPerSeedAndIndependentOfTheCount) {
  const auto& robot = cell().cell.robot;
  const std::vector<Sample> a = generate_samples(robot, setup().person, 40, 11, SampleSet::kOptimisation);
  const std::vector<Sample> b = generate_samples(robot, setup().person, 20, 11, SampleSet::kOptimisation);
  const std::vector<Sample> other_set =
      generate_samples(robot, setup().person, 20, 11, SampleSet::kValidation);
  const std::vector<Sample> other_seed =
      generate_samples(robot, setup().person, 20, 12, SampleSet::kOptimisation);
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(a[i].q, b[i].q);
    EXPECT_EQ(a[i].pose.position, b[i].pose.position);
    EXPECT_EQ(a[i].dimensions.stature_m, b[i].dimensions.stature_m);
    EXPECT_NE(a[i].q, other_set[i].q);
    EXPECT_NE(a[i].q, other_seed[i].q);
  }
  for (const Sample& sample : a) {
    const double radius = sample.pose.position.norm();
    EXPECT_GE(radius, setup().person.radius_min_m);
    EXPECT_LE(radius, setup().person.radius_max_m);
    EXPECT_GT(person_link_distance(robot, sample), 0.0);  // never inside the robot
    for (int j = 0; j < control::kNumJoints; ++j) {
      EXPECT_GE(sample.q[j], robot.joints[j].lower);
      EXPECT_LE(sample.q[j], robot.joints[j].upper);
    }
  }
}

TEST(PlacementSamples, AReachingPersonFacesTheToolWithOneHandOnItsWay) {
  const auto& robot = cell().cell.robot;
  PersonRegion reaching = setup().person;
  reaching.reach = 1.0;
  const std::vector<Sample> samples = generate_samples(robot, reaching, 30, 4, SampleSet::kOptimisation);
  const std::vector<Sample> dummy = generate_samples(robot, setup().person, 30, 4, SampleSet::kOptimisation);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& sample = samples[i];
    EXPECT_NE(sample.pose.hand_set[0], sample.pose.hand_set[1]);  // exactly one arm
    EXPECT_FALSE(dummy[i].pose.hand_set[0] || dummy[i].pose.hand_set[1]);
    control::KinematicsData data;
    control::update_kinematics(robot, sample.q, control::JointVector::Zero(), data);
    const control::Vector3 tool = data.frame[control::kTcpFrame].translation();
    const Eigen::Vector2d towards = (tool.head<2>() - sample.pose.position).normalized();
    EXPECT_GT(sample.pose.heading.dot(towards), 0.999);
    const std::size_t arm = sample.pose.hand_set[0] ? 0 : 1;
    const control::Vector3 shoulder =
        simcell::shoulder_position(sample.dimensions, sample.pose, static_cast<simcell::Arm>(arm));
    // The hand lies on the way from the shoulder to the tool.
    const control::Vector3 to_hand = sample.pose.hand[arm] - shoulder;
    EXPECT_GT(to_hand.normalized().dot((tool - shoulder).normalized()), 0.999);
  }
}

// The distance from a point to the surface of the robot at q (negative inside a capsule).
double robot_surface_distance(const control::RobotModel& robot, const control::JointVector& q,
                              const control::Vector3& point, int only_frame = -1) {
  control::KinematicsData data;
  control::update_kinematics(robot, q, control::JointVector::Zero(), data);
  double nearest = std::numeric_limits<double>::infinity();
  for (const control::Capsule& capsule : robot.capsules) {
    if (only_frame >= 0 && capsule.frame != only_frame) continue;
    const control::Transform& frame = data.frame[static_cast<std::size_t>(capsule.frame)];
    nearest = std::min(
        nearest, control::distance_to_segment(point, frame * capsule.a, frame * capsule.b) - capsule.radius);
  }
  return nearest;
}

TEST(PlacementSetup, TheCloseApproachKeysAreReadAndCheckedWithFileLineAndKey) {
  const auto write = [](const std::string& name, const std::string& person) {
    const std::string path = (std::filesystem::temp_directory_path() / name).string();
    std::ofstream(path) << "format: cellguard-placement/1\nregions:\n  - {link: link_5, surface: side}\n"
                        << "person:\n"
                        << person;
    return path;
  };
  const PlacementSetup read = load_placement_setup(write(
      "setup_close.yaml",
      "  close_reach: 0.5\n  close_gap: [0.05, 0.2]\n  close_seen_within: 0.4\n  close_links: [link_5]\n"));
  EXPECT_EQ(read.person.close_reach, 0.5);
  EXPECT_EQ(read.person.close_gap_min_m, 0.05);
  EXPECT_EQ(read.person.close_gap_max_m, 0.2);
  EXPECT_EQ(read.person.close_seen_within_m, 0.4);
  EXPECT_EQ(read.person.close_links, std::vector<std::string>{"link_5"});
  const PlacementSetup defaults = load_placement_setup(write("setup_plain.yaml", "  reach: 0.2\n"));
  EXPECT_EQ(defaults.person.close_reach, 0.0);
  EXPECT_TRUE(defaults.person.close_links.empty());
  const auto refused = [&](const std::string& person, const std::string& key) {
    try {
      load_placement_setup(write("setup_bad.yaml", person));
      ADD_FAILURE() << "accepted: " << person;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("setup_bad.yaml:"), std::string::npos) << e.what();
    }
  };
  refused("  close_reach: 1.5\n", "close_reach");
  refused("  close_gap: [0.3, 0.1]\n", "close_gap");
  refused("  close_links: []\n", "close_links");
  refused("  close_seen_within: 0\n", "close_seen_within");
}

TEST(PlacementSamples, ACloseApproachHoldsOneHandNearTheChosenLinks) {
  const auto& robot = cell().cell.robot;
  PersonRegion close = setup().person;
  close.close_reach = 1.0;
  close.close_gap_min_m = 0.05;
  close.close_gap_max_m = 0.15;
  close.close_links = {"link_5"};
  const std::vector<Sample> samples = generate_samples(robot, close, 40, 6, SampleSet::kOptimisation);
  const int wrist = robot.frame_index("link_5");
  for (const Sample& sample : samples) {
    ASSERT_TRUE(sample.close);
    ASSERT_NE(sample.pose.hand_set[0], sample.pose.hand_set[1]);  // exactly one hand held out
    const std::size_t arm = sample.pose.hand_set[0] ? 0 : 1;
    const control::Vector3& hand = sample.pose.hand[arm];
    // The hand (its centre: the arm capsule's end) lies at the drawn gap from the wrist's capsule.
    const double gap = robot_surface_distance(robot, sample.q, hand, wrist);
    EXPECT_GE(gap, 0.05 - 0.011);
    EXPECT_LE(gap, 0.15 + 0.011);
    EXPECT_GE(hand.z(), 0.2 - 0.011);
    EXPECT_GT(person_link_distance(robot, sample), 0.0);  // never inside the robot
    // Facing the hand's target.
    const Eigen::Vector2d towards = (hand.head<2>() - sample.pose.position).normalized();
    EXPECT_GT(sample.pose.heading.dot(towards), 0.9);
  }
  // The dummy's samples do not change when the close share is 0.
  PersonRegion none = close;
  none.close_reach = 0.0;
  const std::vector<Sample> dummy = generate_samples(robot, none, 10, 6, SampleSet::kOptimisation);
  const std::vector<Sample> shipped =
      generate_samples(robot, setup().person, 10, 6, SampleSet::kOptimisation);
  for (std::size_t i = 0; i < dummy.size(); ++i) {
    EXPECT_FALSE(dummy[i].close);
    EXPECT_EQ(dummy[i].q, shipped[i].q);
    EXPECT_EQ(dummy[i].pose.position, shipped[i].pose.position);
  }
  PersonRegion unknown = close;
  unknown.close_links = {"link_9"};
  EXPECT_THROW(generate_samples(robot, unknown, 1, 6, SampleSet::kOptimisation), std::invalid_argument);
}

TEST(PlacementSamples, TheCloseShareIsTheOneAskedForWhateverIsDrawnAgain) {
  // A close sample that puts the person inside the robot is drawn again as a close sample, and a far one
  // as a far one: the share of close samples is close_reach, not less.
  const auto& robot = cell().cell.robot;
  PersonRegion region = setup().person;
  region.close_reach = 0.3;
  constexpr int kCount = 4000;
  const std::vector<Sample> samples = generate_samples(robot, region, kCount, 3, SampleSet::kOptimisation);
  const auto close = std::count_if(samples.begin(), samples.end(), [](const Sample& s) { return s.close; });
  const double share = static_cast<double>(close) / kCount;
  const double sigma = std::sqrt(0.3 * 0.7 / kCount);  // binomial, 0.0072
  EXPECT_NEAR(share, 0.3, 4.0 * sigma) << close << " of " << kCount;
}

TEST(PlacementDetection, ACloseApproachCountsOnlyWhereTheBeamMeetsThePersonNearTheRobot) {
  const auto& robot = cell().cell.robot;
  // Zero pose: the spot on link_1 looking along +x sees the legs of a person standing side-on at 1.0 m, the
  // point it meets 0.57 m from the nearest capsule (the wrist's, above it). As a close approach that is too
  // far from the robot at 0.45 m and seen at 0.70 m.
  const control::Spot spot = forward_column_spot(robot);
  const Sample standing = side_on_at(1.0);
  Sample close = standing;
  close.close = true;
  const std::vector<Sample> samples{standing, close};
  const std::vector<control::Spot> spots{spot};
  DetectionSettings near;
  near.close_seen_within_m = 0.45;
  DetectionSettings wide;
  wide.close_seen_within_m = 0.70;
  const DetectionMatrix a = compute_detection_matrix(robot, cell().cell.wire, spots, samples, near);
  const DetectionMatrix b = compute_detection_matrix(robot, cell().cell.wire, spots, samples, wide);
  EXPECT_TRUE(a.detects(0, 0));  // the rule is for close approaches only
  EXPECT_FALSE(a.detects(0, 1));
  EXPECT_TRUE(b.detects(0, 1));
}

TEST(PlacementDetection, TheMatrixDoesNotDependOnTheThreads) {
  const auto& robot = cell().cell.robot;
  const std::vector<CandidateNode> nodes = generate_candidate_nodes(robot, setup(), 0.8);
  const std::vector<control::Spot> spots = node_spots(nodes);
  const std::vector<Sample> samples =
      generate_samples(robot, setup().person, 200, 5, SampleSet::kOptimisation);
  DetectionSettings one;
  one.threads = 1;
  DetectionSettings two;
  two.threads = 2;
  const DetectionMatrix a = compute_detection_matrix(robot, cell().cell.wire, spots, samples, one);
  const DetectionMatrix b = compute_detection_matrix(robot, cell().cell.wire, spots, samples, two);
  int detections = 0;
  for (int n = 0; n < a.nodes(); ++n) {
    for (int s = 0; s < a.samples(); ++s) {
      ASSERT_EQ(a.detects(n, s), b.detects(n, s));
      ASSERT_EQ(a.hit_field(n, s), b.hit_field(n, s));
      detections += a.detects(n, s);
      // Q_i never exceeds the maximum over the person (CF_i >= 0).
      EXPECT_LE(a.hit_field(n, s), a.max_field(s) * (1.0 + 1e-6));
      EXPECT_EQ(a.detects(n, s), a.hit_field(n, s) > 0.0);
    }
    ASSERT_EQ(a.max_field(0), b.max_field(0));
  }
  EXPECT_GT(detections, 0);
}

TEST(PlacementDetection, APersonInFrontWithinRangeIsSeen) {
  const auto& robot = cell().cell.robot;
  // Zero pose: the spot on link_1 looking along +x at 0.22 m height sees the legs of a person standing
  // side-on at 0.7 m on the x axis, not one behind the robot, and not one past the range.
  const control::Spot spot = forward_column_spot(robot);
  const Sample front = side_on_at(0.7);
  Sample behind = front;
  behind.pose.position = {-0.7, 0.0};
  Sample far = front;
  far.pose.position = {1.3, 0.0};
  const std::vector<Sample> samples{front, behind, far};
  const std::vector<control::Spot> spots{spot};
  const DetectionMatrix matrix = compute_detection_matrix(robot, cell().cell.wire, spots, samples, {});
  EXPECT_TRUE(matrix.detects(0, 0));
  EXPECT_GT(matrix.hit_field(0, 0), 0.0);
  EXPECT_FALSE(matrix.detects(0, 1));
  EXPECT_FALSE(matrix.detects(0, 2));
}

TEST(PlacementReport, TheSpotTableLoadsInTheDaemonsFormat) {
  const auto& robot = cell().cell.robot;
  const std::vector<CandidateNode> nodes = generate_candidate_nodes(robot, setup(), 0.8);
  std::vector<control::Spot> chosen;
  for (std::size_t i = 0; i < nodes.size(); i += nodes.size() / 7) chosen.push_back(nodes[i].spot);
  const std::string path = (std::filesystem::temp_directory_path() / "placement_test_table.yaml").string();
  {
    std::ofstream out(path);
    out << spot_table_yaml(robot, chosen, {"made by a test", ""});
  }
  const control::SpotTable table = config::read_spot_table(path, robot);
  ASSERT_EQ(table.spots.size(), chosen.size());
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    EXPECT_EQ(table.spots[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(table.spots[i].channel, static_cast<int>(i));
    EXPECT_EQ(table.spots[i].frame, chosen[i].frame);
    EXPECT_LT((table.spots[i].frame_to_spot.translation() - chosen[i].frame_to_spot.translation()).norm(),
              1e-4);
    EXPECT_LT((table.spots[i].frame_to_spot.linear().col(2) - chosen[i].frame_to_spot.linear().col(2)).norm(),
              1e-4);
  }
  std::filesystem::remove(path);
}

TEST(PlacementReport, AnExtendedTableKeepsItsSpotsAndNumbersTheNewOnesAfterThem) {
  const auto& robot = cell().cell.robot;
  const std::vector<CandidateNode> nodes = generate_candidate_nodes(robot, setup(), 0.8);
  std::vector<control::Spot> spots;
  control::Spot kept_a = nodes[3].spot;
  kept_a.id = 7;
  kept_a.channel = 12;
  control::Spot kept_b = nodes[9].spot;
  kept_b.id = 2;
  kept_b.channel = 4;
  spots = {kept_a, kept_b, nodes[20].spot, nodes[40].spot};
  const std::string path = (std::filesystem::temp_directory_path() / "placement_test_kept.yaml").string();
  {
    std::ofstream out(path);
    out << spot_table_yaml(robot, spots, {"extended by a test"}, 2);
  }
  const control::SpotTable table = config::read_spot_table(path, robot);
  ASSERT_EQ(table.spots.size(), 4u);
  EXPECT_EQ(table.spots[0].id, 7);
  EXPECT_EQ(table.spots[0].channel, 12);
  EXPECT_EQ(table.spots[1].id, 2);
  EXPECT_EQ(table.spots[1].channel, 4);
  EXPECT_EQ(table.spots[2].id, 8);  // after the largest kept id and channel
  EXPECT_EQ(table.spots[2].channel, 13);
  EXPECT_EQ(table.spots[3].id, 9);
  EXPECT_EQ(table.spots[3].channel, 14);
  EXPECT_EQ(table.spots[3].frame, nodes[40].spot.frame);
  std::filesystem::remove(path);
}

TEST(PlacementReport, TheShippedOptimisedTableBeatsTheDefaultOnFreshSamples) {
  const auto& robot = cell().cell.robot;
  const control::SpotTable optimised =
      config::read_spot_table(source_path("config/spots/irb140-20-optimised.yaml"), robot);
  ASSERT_EQ(optimised.spots.size(), 20u);
  // A seed the table was not made with.
  const std::vector<Sample> samples =
      generate_samples(robot, setup().person, 1000, 99, SampleSet::kValidation);
  const auto detected = [&](const std::vector<control::Spot>& spots) {
    const DetectionMatrix matrix = compute_detection_matrix(robot, cell().cell.wire, spots, samples, {});
    std::vector<int> all(spots.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return covered_samples(matrix, all);
  };
  const int by_optimised = detected(optimised.spots);
  EXPECT_GT(by_optimised, detected(cell().cell.spots.spots));
  EXPECT_GE(by_optimised, 890);  // the paper's 89 %; 92.0 % measured (95 % interval 90.1-93.6 %)
}

}  // namespace
}  // namespace cellguard::placement
