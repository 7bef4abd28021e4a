#include "control/robot_model.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "test_model.hpp"

namespace cellguard::control {
namespace {

std::string irb140_xml() {
  std::ifstream in(testing::source_path("config/robots/irb140.urdf"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parses and returns the error message ("" when accepted).
std::string refusal(const std::string& xml) {
  try {
    parse_urdf_model(xml, {}, "test.urdf");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RobotModel, LoadsTheIrb140) {
  const RobotModel& model = testing::irb140();
  EXPECT_EQ(model.name, "abb_irb140");
  EXPECT_EQ(model.frame_names[kBaseFrame], "base_link");
  EXPECT_EQ(model.frame_names[6], "link_6");
  EXPECT_EQ(model.frame_names[kToolFrame], "tool0");
  EXPECT_EQ(model.frame_names[kTcpFrame], "tcp");
  EXPECT_EQ(model.frame_index("link_3"), 3);
  EXPECT_EQ(model.frame_index("nope"), -1);
  EXPECT_EQ(model.capsules.size(), 7u);
  for (const Capsule& c : model.capsules) EXPECT_GT(c.radius, 0.0);
  EXPECT_EQ(refusal(irb140_xml()), "");
}

TEST(RobotModel, RefusesAMissingLimit) {
  const std::string xml = std::regex_replace(irb140_xml(), std::regex("<limit lower=\"-6.98[^/]*/>"), "");
  const std::string message = refusal(xml);
  EXPECT_NE(message.find("joint_6"), std::string::npos) << message;
  EXPECT_NE(message.find("limit"), std::string::npos) << message;
}

TEST(RobotModel, RefusesAMissingVelocityLimit) {
  const std::string xml = replace(irb140_xml(), "velocity=\"4.537856055185257\"", "velocity=\"0\"");
  EXPECT_NE(refusal(xml).find("velocity"), std::string::npos) << refusal(xml);
}

TEST(RobotModel, RefusesFewerThanSixJoints) {
  // Make the last joint fixed: five revolute joints remain.
  const std::string xml = replace(irb140_xml(), "<joint name=\"joint_6\" type=\"revolute\">",
                                  "<joint name=\"joint_6\" type=\"fixed\">");
  const std::string message = refusal(xml);
  EXPECT_NE(message.find("5 revolute joints"), std::string::npos) << message;
}

TEST(RobotModel, RefusesABranch) {
  const std::string xml = replace(irb140_xml(), "</robot>",
                                  "<link name=\"camera\"/><joint name=\"cam\" type=\"fixed\"><parent "
                                  "link=\"link_2\"/><child link=\"camera\"/></joint></robot>");
  const std::string message = refusal(xml);
  EXPECT_NE(message.find("link_2"), std::string::npos) << message;
  EXPECT_NE(message.find("serial chain"), std::string::npos) << message;
}

TEST(RobotModel, RefusesPrismaticAndContinuousJoints) {
  for (const char* type : {"prismatic", "continuous"}) {
    const std::string xml = replace(irb140_xml(), "<joint name=\"joint_4\" type=\"revolute\">",
                                    std::string("<joint name=\"joint_4\" type=\"") + type + "\">");
    const std::string message = refusal(xml);
    EXPECT_NE(message.find("joint_4"), std::string::npos) << message;
  }
}

TEST(RobotModel, RefusesInvalidXmlAndMissingFiles) {
  EXPECT_NE(refusal("<robot name=\"x\"><link name=").find("test.urdf"), std::string::npos);
  try {
    load_urdf_model("/nonexistent/robot.urdf");
    FAIL() << "accepted a missing file";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(RobotModel, RefusesAnUnknownToolFrame) {
  UrdfOptions options;
  options.tool_frame = "gripper";
  try {
    parse_urdf_model(irb140_xml(), options, "test.urdf");
    FAIL() << "accepted an unknown tool frame";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("gripper"), std::string::npos);
  }
}

}  // namespace
}  // namespace cellguard::control
