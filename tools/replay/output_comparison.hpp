#pragma once
// Field-by-field comparison of a recorded cycle's outputs with the replayed ones.

#include <string>
#include <vector>

#include "drivers/cyclelog/log_samples.hpp"

namespace cellguard::replay {

// How far a replayed value may differ from the recorded one. Exact: bit for bit (the same build, the same
// inputs and configuration must give the same doubles). Tolerant: for a log of another build (another
// compiler, flags or commit may round differently), per field, see docs/replay.md.
enum class Match { kExact, kTolerant };

struct FieldDifference {
  std::string field;  // e.g. "q_ref[2]", "level", "fate[7]"
  double recorded = 0.0;
  double replayed = 0.0;
};

// Every output field of `recorded` that `replayed` does not match (in the record's field order). Both
// records must hold outputs (q_ref ... limited, limit_reasons); inputs, ground truth and timing are not
// compared.
std::vector<FieldDifference> compare_outputs(const cyclelog::CycleRecord& recorded,
                                             const cyclelog::CycleRecord& replayed, Match match);

// The tolerance of a field under Match::kTolerant, by the field's name without its index: absolute, in
// the field's SI unit; 0 for codes, counts and flags, which must always match.
double tolerance_of(const std::string& field_name) noexcept;

}  // namespace cellguard::replay
