#include "control/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

namespace cellguard::control {
namespace {

Transform to_transform(const urdf::Pose& pose) {
  Transform t = Transform::Identity();
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

// urdfdom reports why it refuses a document through console_bridge; keep the first error for our message
// instead of letting it print to the console.
class ParserMessages : public console_bridge::OutputHandler {
 public:
  ParserMessages() : previous_(console_bridge::getOutputHandler()) { console_bridge::useOutputHandler(this); }
  ~ParserMessages() override { console_bridge::useOutputHandler(previous_); }
  ParserMessages(const ParserMessages&) = delete;
  ParserMessages& operator=(const ParserMessages&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error_.empty()) first_error_ = text;
  }
  const std::string& first_error() const { return first_error_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string first_error_;
};

[[noreturn]] void refuse(const std::string& source, const std::string& what) {
  throw ModelError(source + ": " + what);
}

void add_collision_capsules(const urdf::Link& link, int frame, const Transform& link_to_frame,
                            std::vector<Capsule>& out) {
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    const Transform pose = link_to_frame * to_transform(collision->origin);
    Capsule capsule;
    capsule.frame = frame;
    if (collision->geometry->type == urdf::Geometry::CYLINDER) {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
      const Vector3 half = pose.linear() * Vector3(0, 0, 0.5 * cylinder.length);
      capsule.a = pose.translation() - half;
      capsule.b = pose.translation() + half;
      capsule.radius = cylinder.radius;
    } else if (collision->geometry->type == urdf::Geometry::SPHERE) {
      const auto& sphere = static_cast<const urdf::Sphere&>(*collision->geometry);
      capsule.a = capsule.b = pose.translation();
      capsule.radius = sphere.radius;
    } else {
      continue;  // boxes and meshes are not used for self-detection
    }
    out.push_back(capsule);
  }
}

}  // namespace

int RobotModel::frame_index(std::string_view frame_name) const {
  for (int i = 0; i < kNumFrames; ++i) {
    if (frame_names[i] == frame_name) return i;
  }
  return -1;
}

RobotModel parse_urdf_model(const std::string& xml, const UrdfOptions& options, const std::string& source) {
  urdf::ModelInterfaceSharedPtr urdf_model;
  std::string parser_error;
  {
    ParserMessages messages;
    urdf_model = urdf::parseURDF(xml);
    parser_error = messages.first_error();
  }
  if (!urdf_model) {
    refuse(source,
           "not a valid URDF document" + (parser_error.empty() ? std::string() : ": " + parser_error));
  }
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) refuse(source, "URDF has no root link");

  RobotModel model;
  model.name = urdf_model->getName();
  model.frame_names[kBaseFrame] = root->name;
  model.frame_names[kTcpFrame] = options.tcp_name;
  model.tool_to_tcp = options.tool_to_tcp;

  // Walk the chain from the root. Fixed joints are folded into the next joint's origin (before joint 6)
  // or into the tool transform (after it).
  urdf::LinkConstSharedPtr link = root;
  Transform pending = Transform::Identity();  // from the last movable frame to `link`
  int revolute = 0;
  int last_frame = kBaseFrame;
  add_collision_capsules(*root, kBaseFrame, Transform::Identity(), model.capsules);
  bool tool_found = false;
  while (!link->child_joints.empty()) {
    if (link->child_joints.size() != 1) {
      refuse(source, "link '" + link->name + "' has " + std::to_string(link->child_joints.size()) +
                         " child joints; a serial chain is required");
    }
    const urdf::JointConstSharedPtr joint = link->child_joints.front();
    const urdf::LinkConstSharedPtr child = urdf_model->getLink(joint->child_link_name);
    if (!child) refuse(source, "joint '" + joint->name + "' names a missing child link");
    const Transform origin = pending * to_transform(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::REVOLUTE) {
      if (revolute == kNumJoints) refuse(source, "more than six revolute joints (at '" + joint->name + "')");
      if (!joint->limits) refuse(source, "joint '" + joint->name + "' has no <limit>");
      const auto& limits = *joint->limits;
      if (!(limits.lower < limits.upper)) {
        refuse(source, "joint '" + joint->name + "' has no position range (lower must be below upper)");
      }
      if (!(limits.velocity > 0.0)) {
        refuse(source, "joint '" + joint->name + "' has no velocity limit (limit velocity must be > 0)");
      }
      const Vector3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (!(axis.norm() > 0.5)) refuse(source, "joint '" + joint->name + "' has a zero axis");
      JointModel& jm = model.joints[revolute];
      jm.name = joint->name;
      jm.origin = origin;
      jm.axis = axis.normalized();
      jm.lower = limits.lower;
      jm.upper = limits.upper;
      jm.max_velocity = limits.velocity;
      ++revolute;
      last_frame = revolute;
      model.frame_names[revolute] = child->name;
      pending = Transform::Identity();
      add_collision_capsules(*child, revolute, Transform::Identity(), model.capsules);
    } else if (joint->type == urdf::Joint::FIXED) {
      pending = origin;
      const bool after_wrist = revolute == kNumJoints;
      if (after_wrist && !tool_found &&
          (options.tool_frame.empty() ? child->child_joints.empty() : child->name == options.tool_frame)) {
        model.frame_names[kToolFrame] = child->name;
        model.flange_to_tool = pending;
        tool_found = true;
      }
      add_collision_capsules(*child, last_frame, pending, model.capsules);
    } else {
      refuse(source,
             "joint '" + joint->name + "' is neither revolute nor fixed; only revolute arms are supported");
    }
    link = child;
  }
  if (revolute != kNumJoints) {
    refuse(source,
           "the chain has " + std::to_string(revolute) + " revolute joints; exactly six are required");
  }
  if (!tool_found) {
    if (!options.tool_frame.empty()) {
      refuse(source, "tool frame '" + options.tool_frame + "' is not a link after the sixth joint");
    }
    // No fixed tool link: the flange itself is the tool frame.
    model.frame_names[kToolFrame] = model.frame_names[kNumJoints];
  }
  return model;
}

RobotModel load_urdf_model(const std::string& path, const UrdfOptions& options) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_urdf_model(buffer.str(), options, path);
}

}  // namespace cellguard::control
