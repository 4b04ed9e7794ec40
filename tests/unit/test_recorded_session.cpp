// The recorded-session reader of the in-process replay tests (tests/unit/recorded_session.hpp) on the
// committed session tests/data/bags/box_session.mcap: messages in log order with decoded values, and the
// recorded steps of a component -- from the old schema (`component`) and the current one (`component_name`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "mcap.hpp"
#include "recorded_session.hpp"

namespace {

using vpsc::test::RecordedSession;

std::string boxSession() {
  return std::string(VPSC_TEST_DATA_DIR) + "/bags/box_session.mcap";
}

TEST(RecordedSession, MessagesOfATopicInLogOrderWithDecodedValues) {
  const RecordedSession session(boxSession());
  const auto states = session.messages("vpsc/joint_states");
  ASSERT_EQ(states.size(), 830u);
  for (size_t i = 1; i < states.size(); ++i) {
    EXPECT_LT(states[i - 1].index, states[i].index);
    EXPECT_LE(states[i - 1].log_time_ns, states[i].log_time_ns);
  }
  // The first sample, as `vpsc-bag export` prints it: the key, a nested stamp, strings and doubles in
  // sequences (exact: the 17 digits written give back the recorded double).
  const auto& first = states.front();
  EXPECT_EQ(first.topic, "vpsc/joint_states");
  EXPECT_EQ(first.key, "manipulator");
  EXPECT_EQ(first.value.text("arm"), "manipulator");
  EXPECT_EQ(first.value.integer("header.stamp.sec"), 1797357474);
  EXPECT_EQ(first.value.unsignedInteger("header.stamp.nanosec"), 413748865u);
  ASSERT_EQ(first.value.count("name"), 6u);
  EXPECT_EQ(first.value.text("name[0]"), "shoulder_pan_joint");
  EXPECT_EQ(first.value.text("name[5]"), "wrist_3_joint");
  const std::vector<double> position = first.value.numbers("position");
  ASSERT_EQ(position.size(), 6u);
  EXPECT_EQ(position[0], -0.8523);
  EXPECT_EQ(position[5], -2.4231);
  EXPECT_EQ(first.value.count("effort"), 0u);  // an empty sequence
  EXPECT_FALSE(first.value.has("position[6]"));
  EXPECT_THROW(first.value.number("no_such_field"), std::runtime_error);
  EXPECT_THROW(first.value.number("arm"), std::runtime_error);  // a string is not a number

  // An enum by its name, a sequence of structs.
  const auto goals = session.messages("vpsc/viewpoint_goal");
  ASSERT_EQ(goals.size(), 448u);
  EXPECT_EQ(goals.front().value.text("mode"), "MODE_AUTO");
  EXPECT_EQ(goals.front().value.count("weights"), 1u);
  EXPECT_EQ(goals.front().value.text("weights[0].name"), "camera_nudge");
  EXPECT_EQ(goals.front().value.number("weights[0].weight"), 0.0);
  EXPECT_TRUE(session.messages("vpsc/no_such_topic").empty());
}

TEST(RecordedSession, StepsOfOneComponentFromTheOldSchema) {
  const RecordedSession session(boxSession());
  const auto solver = session.steps("vpsc-solver");
  const auto arbiter = session.steps("vpsc-arbiter");
  ASSERT_EQ(solver.size(), 334u);
  EXPECT_EQ(solver.size() + arbiter.size(), session.messages("vpsc/steps").size());
  // The first solver step (as `vpsc-bag export --topic vpsc/steps` prints it).
  const auto& s = solver.front();
  EXPECT_EQ(s.component, "vpsc-solver");
  EXPECT_EQ(s.index, 4u);
  EXPECT_EQ(s.stamp.sec, 1797357474);
  EXPECT_EQ(s.stamp.nanosec, 541508125u);
  EXPECT_EQ(s.dt_s, 0.0057021490000000001);
  EXPECT_EQ(s.events, 0u);
  EXPECT_EQ(s.evaluation_limit, 0u);
  ASSERT_EQ(s.inputs.size(), 3u);
  EXPECT_EQ(s.inputs[0].topic, "vpsc/joint_states");
  EXPECT_EQ(s.inputs[0].key, "manipulator");
  EXPECT_EQ(s.inputs[1].key, "camera_arm");
  EXPECT_EQ(s.inputs[2].topic, "vpsc/ee_goal");
  EXPECT_EQ(s.inputs[2].key, "");
  EXPECT_EQ(s.inputs[2].stamp.sec, 1797357474);
  EXPECT_EQ(s.inputs[2].stamp.nanosec, 541306980u);
  // Each listed input is a recorded sample of that topic, key and stamp.
  for (const auto& in : s.inputs) {
    const long long i = session.sampleOf(in);
    ASSERT_GE(i, 0) << in.topic;
    const auto m = session.message(static_cast<size_t>(i));
    EXPECT_EQ(m.topic, in.topic);
    EXPECT_EQ(m.key, in.key);
    EXPECT_EQ(m.value.integer("header.stamp.sec"), in.stamp.sec);
    EXPECT_EQ(m.value.unsignedInteger("header.stamp.nanosec"), in.stamp.nanosec);
  }
  // A stamp no sample has.
  auto missing = s.inputs[2];
  missing.stamp.nanosec += 1;
  EXPECT_EQ(session.sampleOf(missing), -1);
  for (size_t k = 1; k < solver.size(); ++k) EXPECT_LT(solver[k - 1].message, solver[k].message);
  EXPECT_TRUE(session.steps("vpsc-nobody").empty());
}

TEST(RecordedSession, StepsFromTheCurrentSchema) {
  // The same steps with the member named as today's IDL names it (`component_name`): the bytes are the same,
  // only the schema's text differs.
  const RecordedSession old_session(boxSession());
  const vpsc::bag::McapFile& f = old_session.bag().file();
  const vpsc::bag::Channel* steps = f.channelOf("vpsc/steps");
  ASSERT_NE(steps, nullptr);
  const vpsc::bag::Schema& schema = f.schemas.at(steps->schema_id);
  std::string idl = schema.data;
  const std::string old_member = "@key string<31> component;";
  const size_t at = idl.find(old_member);
  ASSERT_NE(at, std::string::npos);
  idl.replace(at, old_member.size(), "@key string<31> component_name;");
  const std::string path =
      ::testing::TempDir() + "/vpsc_recorded_session_" + std::to_string(::getpid()) + ".mcap";
  {
    vpsc::bag::McapWriter w(path);
    const uint16_t channel = w.addChannel(w.addSchema(schema.name, schema.encoding, idl), steps->topic,
                                          steps->message_encoding, steps->metadata);
    for (const auto& m : f.messages) {
      if (m.channel_id != steps->id) continue;
      w.write(channel, m.log_time_ns, m.publish_time_ns, reinterpret_cast<const uint8_t*>(m.data.data()),
              m.data.size());
    }
    w.close();
  }
  const RecordedSession renamed(path);
  const auto a = old_session.steps("vpsc-solver"), b = renamed.steps("vpsc-solver");
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].index, b[k].index);
    EXPECT_EQ(a[k].dt_s, b[k].dt_s);
    EXPECT_EQ(a[k].inputs.size(), b[k].inputs.size());
  }
  ::unlink(path.c_str());
}

}  // namespace
