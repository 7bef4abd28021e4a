#include "drivers/egm/codec.hpp"

#include <google/protobuf/arena.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <cmath>
#include <numbers>

#include "egm.pb.h"

namespace cellguard::egm {
namespace {

using google::protobuf::internal::WireFormatLite;

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kMetrePerMm = 1e-3;

// Wire types of the top-level EgmRobot fields the schema declares, or -1 for a field it does not declare.
int declared_robot_wire_type(int number) noexcept {
  switch (number) {
    case abb::egm::EgmRobot::kHeaderFieldNumber:
    case abb::egm::EgmRobot::kFeedBackFieldNumber:
    case abb::egm::EgmRobot::kPlannedFieldNumber:
    case abb::egm::EgmRobot::kMotorStateFieldNumber:
    case abb::egm::EgmRobot::kMciStateFieldNumber:
    case abb::egm::EgmRobot::kRapidExecStateFieldNumber:
      return WireFormatLite::WIRETYPE_LENGTH_DELIMITED;
    case abb::egm::EgmRobot::kMciConvergenceMetFieldNumber:
      return WireFormatLite::WIRETYPE_VARINT;
    case abb::egm::EgmRobot::kUtilizationRateFieldNumber:
      return WireFormatLite::WIRETYPE_FIXED64;
    default:
      return -1;
  }
}

// Copies the declared top-level fields of `in` to `out`; false if the framing is broken or a declared
// field has the wrong wire type. Protobuf merges
// repeated occurrences of a field, so parsing the copy gives the same message minus the unknown fields.
bool strip_unknown_fields(std::span<const std::uint8_t> in, std::span<std::uint8_t> out,
                          std::size_t& out_size) noexcept {
  google::protobuf::io::CodedInputStream input(in.data(), static_cast<int>(in.size()));
  out_size = 0;
  while (true) {
    const int start = input.CurrentPosition();
    const std::uint32_t tag = input.ReadTag();
    if (tag == 0) return input.CurrentPosition() == static_cast<int>(in.size());  // clean end only
    if (WireFormatLite::GetTagWireType(tag) == WireFormatLite::WIRETYPE_END_GROUP) return false;
    if (!WireFormatLite::SkipField(&input, tag)) return false;
    const int wire_type = declared_robot_wire_type(WireFormatLite::GetTagFieldNumber(tag));
    if (wire_type < 0) continue;
    // Protobuf would keep a declared field with the wrong wire type as an unknown field; it is an error.
    if (wire_type != static_cast<int>(WireFormatLite::GetTagWireType(tag))) return false;
    const auto length = static_cast<std::size_t>(input.CurrentPosition() - start);
    for (std::size_t i = 0; i < length; ++i) out[out_size + i] = in[static_cast<std::size_t>(start) + i];
    out_size += length;
  }
}

bool read_joints(const abb::egm::EgmJoints& joints, orca::JointVector& rad) noexcept {
  if (joints.joints_size() != static_cast<int>(orca::kJoints)) return false;
  for (std::size_t i = 0; i < orca::kJoints; ++i) rad[i] = joints.joints(static_cast<int>(i)) * kRadPerDeg;
  return true;
}

bool all_finite(const orca::JointVector& v) noexcept {
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

void write_degrees(const orca::JointVector& rad, abb::egm::EgmJoints& joints) {
  joints.mutable_joints()->Reserve(static_cast<int>(orca::kJoints));
  for (const double x : rad) joints.add_joints(x * kDegPerRad);
}

}  // namespace

struct EgmCodec::Impl {
  // The arena's first block: reset per datagram, never released to the heap while the codec lives.
  std::array<char, kArenaBlockSize> block{};
  std::array<std::uint8_t, kMaxDatagram> stripped{};
  google::protobuf::Arena arena;

  static google::protobuf::ArenaOptions options(std::array<char, kArenaBlockSize>& block) {
    google::protobuf::ArenaOptions o;
    o.initial_block = block.data();
    o.initial_block_size = block.size();
    return o;
  }
  Impl() : arena(options(block)) {}
};

EgmCodec::EgmCodec() : impl_(std::make_unique<Impl>()) {}
EgmCodec::~EgmCodec() = default;

bool allows_commanding(const EgmFeedback& feedback) noexcept {
  return feedback.motor == MotorState::on && feedback.mci == MciState::running &&
         (feedback.rapid == RapidExecState::running || feedback.rapid == RapidExecState::undefined);
}

DecodeError EgmCodec::decode_robot(std::span<const std::uint8_t> datagram, EgmFeedback& out) noexcept {
  if (datagram.size() > kMaxDatagram) return DecodeError::too_large;
  std::size_t stripped_size = 0;
  if (!strip_unknown_fields(datagram, impl_->stripped, stripped_size)) return DecodeError::unparseable;

  // Reset here, not after use: the calling thread then owns the arena's first block.
  impl_->arena.Reset();
  auto* robot = google::protobuf::Arena::CreateMessage<abb::egm::EgmRobot>(&impl_->arena);
  if (!robot->ParseFromArray(impl_->stripped.data(), static_cast<int>(stripped_size))) {
    return DecodeError::unparseable;
  }
  if (!robot->has_header() || !robot->header().has_seqno()) return DecodeError::missing_header;

  EgmFeedback f;
  if (!robot->has_feedback() || !robot->feedback().has_joints() ||
      !read_joints(robot->feedback().joints(), f.robot.q)) {
    return DecodeError::missing_joints;
  }
  f.has_planned = robot->has_planned() && robot->planned().has_joints();
  if (f.has_planned) {
    if (!read_joints(robot->planned().joints(), f.robot.q_ref_ctrl)) return DecodeError::missing_joints;
  } else {
    f.robot.q_ref_ctrl = f.robot.q;
  }
  if (!all_finite(f.robot.q) || !all_finite(f.robot.q_ref_ctrl)) return DecodeError::not_finite;

  const auto& cartesian = robot->feedback().cartesian();
  f.has_tcp_position = robot->feedback().has_cartesian() && cartesian.has_pos();
  if (f.has_tcp_position) {
    f.tcp_position_m = {cartesian.pos().x() * kMetrePerMm, cartesian.pos().y() * kMetrePerMm,
                        cartesian.pos().z() * kMetrePerMm};
    for (const double x : f.tcp_position_m) {
      if (!std::isfinite(x)) return DecodeError::not_finite;
    }
  }
  f.utilization_rate = robot->utilizationrate();
  if (!std::isfinite(f.utilization_rate)) return DecodeError::not_finite;

  f.seqno = robot->header().seqno();
  f.tm_ms = robot->header().tm();
  f.motor = static_cast<MotorState>(robot->motorstate().state());
  f.mci = static_cast<MciState>(robot->mcistate().state());
  f.rapid = static_cast<RapidExecState>(robot->rapidexecstate().state());
  f.mci_convergence_met = robot->mciconvergencemet();

  f.robot.seq = static_cast<std::int32_t>(f.seqno);
  f.robot.t_ctrl_us = static_cast<std::int64_t>(f.tm_ms) * 1000;
  if (f.motor == MotorState::on) f.robot.status |= orca::status_mask(orca::StatusBit::motors_on);
  if (f.mci == MciState::running &&
      (f.rapid == RapidExecState::running || f.rapid == RapidExecState::undefined)) {
    f.robot.status |= orca::status_mask(orca::StatusBit::external_control_active);
  }
  out = f;
  return DecodeError::none;
}

EncodeResult EgmCodec::encode_sensor(const orca::JointCommand& command, bool with_speed_ref,
                                     std::span<std::uint8_t> out) noexcept {
  if (!all_finite(command.q_ref) || (with_speed_ref && !all_finite(command.qd_ref))) {
    return {EncodeError::not_finite, 0};
  }
  impl_->arena.Reset();
  auto* sensor = google::protobuf::Arena::CreateMessage<abb::egm::EgmSensor>(&impl_->arena);
  auto* header = sensor->mutable_header();
  header->set_seqno(static_cast<std::uint32_t>(command.seq));
  header->set_tm(static_cast<std::uint32_t>(command.t_pc_us / 1000));  // wraps like the controller's tm
  header->set_mtype(abb::egm::EgmHeader::MSGTYPE_CORRECTION);
  write_degrees(command.q_ref, *sensor->mutable_planned()->mutable_joints());
  if (with_speed_ref) write_degrees(command.qd_ref, *sensor->mutable_speedref()->mutable_joints());

  const std::size_t size = sensor->ByteSizeLong();
  if (size > out.size()) return {EncodeError::buffer_too_small, 0};
  sensor->SerializeWithCachedSizesToArray(out.data());
  return {EncodeError::none, size};
}

std::string_view to_text(DecodeError error) noexcept {
  switch (error) {
    case DecodeError::none:
      return "none";
    case DecodeError::too_large:
      return "datagram too large";
    case DecodeError::unparseable:
      return "unparseable";
    case DecodeError::missing_header:
      return "missing header";
    case DecodeError::missing_joints:
      return "missing joints";
    case DecodeError::not_finite:
      return "not finite";
  }
  return "unknown";
}

std::string_view to_text(EncodeError error) noexcept {
  switch (error) {
    case EncodeError::none:
      return "none";
    case EncodeError::not_finite:
      return "not finite";
    case EncodeError::buffer_too_small:
      return "buffer too small";
  }
  return "unknown";
}

}  // namespace cellguard::egm
