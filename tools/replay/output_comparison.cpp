#include "tools/replay/output_comparison.hpp"

#include <cmath>
#include <cstring>
#include <string_view>

namespace cellguard::replay {
namespace {

struct Tolerance {
  std::string_view field;
  double absolute;
};

// A different build changes the last bits of a double; the controller integrates q_ref and carries its
// filters over cycles, so the differences grow slowly along a run. These bounds stay far below anything
// that changes what the robot does (1 urad, 1 um, 1e-6 of a release factor).
constexpr Tolerance kTolerances[] = {
    {"q_ref", 1e-6}, {"qd_ref", 1e-5},     {"cdf_n", 1e-6},         {"m", 1e-6},
    {"f", 1e-6},     {"qd_evasion", 1e-5}, {"task_time_s", 1e-9},   {"e_pos", 1e-6},
    {"e_ori", 1e-6}, {"x_pos", 1e-6},      {"x_pos_desired", 1e-6},
};

bool same_bits(double a, double b) noexcept { return std::memcmp(&a, &b, sizeof a) == 0; }

class Comparator {
 public:
  Comparator(Match match, std::vector<FieldDifference>& out) : match_(match), out_(out) {}

  void value(const char* name, double recorded, double replayed, int index = -1) {
    if (same_bits(recorded, replayed)) return;
    if (match_ == Match::kTolerant) {
      const double tolerance = tolerance_of(name);
      if (std::isnan(recorded) && std::isnan(replayed)) return;
      if (std::fabs(recorded - replayed) <= tolerance) return;
    }
    std::string field = name;
    if (index >= 0) field += "[" + std::to_string(index) + "]";
    out_.push_back({field, recorded, replayed});
  }

  template <std::size_t N>
  void array(const char* name, const std::array<double, N>& recorded, const std::array<double, N>& replayed) {
    for (std::size_t i = 0; i < N; ++i) value(name, recorded[i], replayed[i], static_cast<int>(i));
  }

  void per_spot(const char* name, const cyclelog::PerSpot<std::uint8_t>& recorded,
                const cyclelog::PerSpot<std::uint8_t>& replayed) {
    if (recorded.size() != replayed.size()) {
      out_.push_back({std::string(name) + ".size", static_cast<double>(recorded.size()),
                      static_cast<double>(replayed.size())});
      return;
    }
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      value(name, recorded[i], replayed[i], static_cast<int>(i));
    }
  }

 private:
  Match match_;
  std::vector<FieldDifference>& out_;
};

}  // namespace

double tolerance_of(const std::string& field_name) noexcept {
  for (const Tolerance& t : kTolerances) {
    if (t.field == field_name) return t.absolute;
  }
  return 0.0;
}

std::vector<FieldDifference> compare_outputs(const cyclelog::CycleRecord& recorded,
                                             const cyclelog::CycleRecord& replayed, Match match) {
  std::vector<FieldDifference> out;
  Comparator c(match, out);
  c.array("q_ref", recorded.q_ref, replayed.q_ref);
  c.array("qd_ref", recorded.qd_ref, replayed.qd_ref);
  c.value("hold", recorded.hold, replayed.hold);
  c.value("cdf_n", recorded.cdf_n, replayed.cdf_n);
  c.value("cdf_n_spot", recorded.cdf_n_spot, replayed.cdf_n_spot);
  c.value("m", recorded.m, replayed.m);
  c.value("f", recorded.f, replayed.f);
  c.value("level", recorded.level, replayed.level);
  c.value("detected_points", recorded.detected_points, replayed.detected_points);
  c.per_spot("fate", recorded.fate, replayed.fate);
  c.array("qd_evasion", recorded.qd_evasion, replayed.qd_evasion);
  c.value("phase", recorded.phase, replayed.phase);
  c.value("task_time_s", recorded.task_time_s, replayed.task_time_s);
  c.array("e_pos", recorded.e_pos, replayed.e_pos);
  c.array("e_ori", recorded.e_ori, replayed.e_ori);
  c.array("x_pos", recorded.x_pos, replayed.x_pos);
  c.array("x_pos_desired", recorded.x_pos_desired, replayed.x_pos_desired);
  c.value("override_reason", recorded.override_reason, replayed.override_reason);
  c.value("override_spot", recorded.override_spot, replayed.override_spot);
  c.value("limited", recorded.limited, replayed.limited);
  c.value("limit_reasons", recorded.limit_reasons, replayed.limit_reasons);
  return out;
}

}  // namespace cellguard::replay
