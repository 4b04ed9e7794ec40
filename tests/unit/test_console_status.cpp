// The console's figures and frames (solver/console): the status JSON (nulls before anything, every field and
// its age), the latency series and the stamp matching (against a sorted reference on seeded random data),
// event rates, and the camera frame's layout and round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "camera_frame.hpp"
#include "console_status.hpp"
#include "latency.hpp"
#include "operator_packet.hpp"

using namespace vpsc::console;
using Json = nlohmann::json;

namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";
constexpr int64_t kWall0 = 1797219135000000000;

ConsoleCore makeCore() {
  ConsoleOptions o;
  o.token = kToken;
  o.console_name = "vpsc-console@laptop";
  o.pair_name = "ur5_pair";
  return ConsoleCore(o, {webAsset("/index.html", "<!DOCTYPE html>")});
}

std::string packet(uint32_t sequence) {
  vpsc::input::OperatorSample s;
  s.sequence = sequence;
  const auto p = vpsc::input::encodePacket(s);
  return std::string(reinterpret_cast<const char*>(p.data()), p.size());
}

// The nearest-rank quantile of a sorted copy, computed here independently of vpsc::percentile.
double reference(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::llround(p * static_cast<double>(v.size() - 1)));
  return v[rank];
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// The status JSON

TEST(ConsoleStatus, EverythingIsNullBeforeItsFirstSample) {
  const ConsoleCore core = makeCore();
  const Json j = Json::parse(statusJson(GraphView{}, core, 5.0, kWall0));
  EXPECT_EQ(j, Json::parse(R"({"op":"status","serverTimeNs":1797219135000000000,"mode":null,"visibility":null,
    "gate":null,"solver":null,"input":null,"mapper":null,"latency":null,"camera":null,"components":[],
    "console":{"clients":0,"controller":null,"accepted":0,"refused":{}}})"));
}

TEST(ConsoleStatus, EveryFieldWithItsAge) {
  ConsoleCore core = makeCore();
  GraphView v;
  v.mode = GraphView::ModeState{GraphView::Mode::kExploration, true, false, 9.0};
  v.visibility = GraphView::Visibility{false, true, 0.25, "scene object 'box_wall_front'", "ray_cast", 9.5};
  v.gate = GraphView::Gate{GraphView::GateState::kLatched, true, false, true, true, false, "collision",
                           "manipulator: contact with 'table'", 1234, 7, 8.0};
  v.solver = GraphView::Solver{GraphView::SolverState::kCollisionHeld, "would collide", 2.5, 0.01, 0.02, 0.05,
                               9.99};
  v.ee_goal = GraphView::EeGoal{true, kWall0 + 4'500'000, kWall0, 9.9};
  v.camera = GraphView::Camera{1280, 720, 29.97, 9.96};
  v.setComponent({"vpsc-solver", GraphView::Level::kOk, "solving at 100 Hz", 9.2});
  v.setComponent({"vpsc-input-mapper", GraphView::Level::kWarn, "no operator input for 300 ms", 9.3});
  v.setComponent({"vpsc-arbiter", GraphView::Level::kError, "old", 1.0});
  v.setComponent({"vpsc-arbiter", GraphView::Level::kOk, "viewpoint search idle", 9.4});  // replaces it
  const double now = 10.0;
  const Json j = Json::parse(statusJson(v, core, now, kWall0 + 1));
  EXPECT_EQ(j.at("serverTimeNs"), kWall0 + 1);
  EXPECT_EQ(j.at("mode"), Json::parse(R"({"mode":"exploration","recovering":true,"returning":false,"ageMs":1000})"));
  EXPECT_EQ(j.at("visibility"), Json::parse(R"({"visible":false,"targetInView":true,"clearFraction":0.25,
    "blocker":"scene object 'box_wall_front'","source":"ray_cast","ageMs":500})"));
  EXPECT_EQ(j.at("gate"), Json::parse(R"({"state":"latched","latched":true,"sending":false,"initialized":true,
    "holdingManipulator":true,"holdingCamera":false,"lastViolation":"collision",
    "lastReason":"manipulator: contact with 'table'","forwarded":1234,"refused":7,"ageMs":2000})"));
  EXPECT_EQ(j.at("solver").at("state"), "collision_held");
  EXPECT_EQ(j.at("solver").at("message"), "would collide");
  EXPECT_DOUBLE_EQ(j.at("solver").at("solveMs").get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(j.at("solver").at("eeErrorM").get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(j.at("solver").at("eeErrorRad").get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(j.at("solver").at("minClearanceM").get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j.at("solver").at("ageMs").get<double>(), 10.0);
  EXPECT_EQ(j.at("solver").size(), 7u);
  EXPECT_EQ(j.at("input").at("engaged"), true);
  EXPECT_DOUBLE_EQ(j.at("input").at("inputAgeAtMapperMs").get<double>(), 4.5);
  EXPECT_DOUBLE_EQ(j.at("input").at("ageMs").get<double>(), 100.0);
  EXPECT_EQ(j.at("mapper"), Json::parse(R"({"level":"warn","message":"no operator input for 300 ms","ageMs":700})"));
  EXPECT_EQ(j.at("camera").at("width"), 1280);
  EXPECT_EQ(j.at("camera").at("height"), 720);
  EXPECT_DOUBLE_EQ(j.at("camera").at("rateHz").get<double>(), 29.97);
  EXPECT_DOUBLE_EQ(j.at("camera").at("ageMs").get<double>(), 40.0);
  // The components by name, each once.
  ASSERT_EQ(j.at("components").size(), 3u);
  EXPECT_EQ(j["components"][0], Json::parse(R"({"name":"vpsc-arbiter","level":"ok",
    "message":"viewpoint search idle","ageMs":600})"));
  EXPECT_EQ(j["components"][1].at("name"), "vpsc-input-mapper");
  EXPECT_EQ(j["components"][2].at("name"), "vpsc-solver");
  EXPECT_EQ(j["components"][2].at("level"), "ok");
  EXPECT_EQ(j.at("latency"), nullptr);
}

TEST(ConsoleStatus, AgesAreRoundedToATenthOfAMillisecondAndNeverNegative) {
  const ConsoleCore core = makeCore();
  GraphView v;
  v.mode = GraphView::ModeState{GraphView::Mode::kAuto, false, false, 1.0};
  EXPECT_DOUBLE_EQ(Json::parse(statusJson(v, core, 1.01234, 0))["mode"]["ageMs"].get<double>(), 12.3);
  EXPECT_DOUBLE_EQ(Json::parse(statusJson(v, core, 1.01236, 0))["mode"]["ageMs"].get<double>(), 12.4);
  // Received "after" now (the node read the clock before another thread's sample): age 0.
  EXPECT_DOUBLE_EQ(Json::parse(statusJson(v, core, 0.5, 0))["mode"]["ageMs"].get<double>(), 0.0);
}

TEST(ConsoleStatus, NonFiniteNumbersAreNullAndAMissingSourceStampHasNoInputAge) {
  const ConsoleCore core = makeCore();
  GraphView v;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  v.solver = GraphView::Solver{GraphView::SolverState::kWaiting, "", nan, inf, -inf, nan, 1.0};
  v.visibility = GraphView::Visibility{true, true, nan, "nothing", "aruco", 1.0};
  v.ee_goal = GraphView::EeGoal{false, kWall0, 0, 1.0};
  v.camera = GraphView::Camera{640, 360, nan, 1.0};
  const Json j = Json::parse(statusJson(v, core, 2.0, 0));
  for (const char* key : {"solveMs", "eeErrorM", "eeErrorRad", "minClearanceM"}) {
    EXPECT_TRUE(j["solver"][key].is_null()) << key;
  }
  EXPECT_TRUE(j["visibility"]["clearFraction"].is_null());
  EXPECT_TRUE(j["camera"]["rateHz"].is_null());
  EXPECT_TRUE(j["input"]["inputAgeAtMapperMs"].is_null());
  EXPECT_EQ(j["input"]["engaged"], false);
  EXPECT_EQ(j["solver"]["state"], "waiting");
  EXPECT_EQ(j["visibility"]["source"], "aruco");
}

// Found at the merge (the docs' screenshot read "engaged, ? at the mapper -- STALE"): the mapper's held goals,
// republished without a source stamp, blanked the input age; the last stamped input's age is shown instead.
TEST(ConsoleStatus, AHeldGoalWithoutASourceStampKeepsTheAgeOfTheLastInputBehindIt) {
  const ConsoleCore core = makeCore();
  GraphView v;
  v.setEeGoal(GraphView::EeGoal{true, kWall0, kWall0 - 4000000, 1.0});  // made from an input 4 ms old
  EXPECT_EQ(Json::parse(statusJson(v, core, 1.0, 0))["input"]["inputAgeAtMapperMs"], 4.0);
  v.setEeGoal(GraphView::EeGoal{true, kWall0 + 300000000, 0, 1.3});  // held, republished 0.3 s later
  const Json j = Json::parse(statusJson(v, core, 1.3, 0));
  EXPECT_EQ(j["input"]["inputAgeAtMapperMs"], 304.0);
  EXPECT_EQ(j["input"]["engaged"], true);
  v.setEeGoal(GraphView::EeGoal{true, kWall0 + 310000000, kWall0 + 308000000, 1.31});  // input again
  EXPECT_EQ(Json::parse(statusJson(v, core, 1.31, 0))["input"]["inputAgeAtMapperMs"], 2.0);
  GraphView never;  // no stamped goal yet: no age
  never.setEeGoal(GraphView::EeGoal{false, kWall0, 0, 1.0});
  EXPECT_TRUE(Json::parse(statusJson(never, core, 1.0, 0))["input"]["inputAgeAtMapperMs"].is_null());
}

TEST(ConsoleStatus, InvalidUtf8FromTheGraphIsReplacedNotThrown) {
  const ConsoleCore core = makeCore();
  GraphView v;
  v.setComponent({"vpsc-x\xff", GraphView::Level::kError, "bad \xc3", 1.0});
  std::string text;
  ASSERT_NO_THROW(text = statusJson(v, core, 2.0, 0));
  const Json j = Json::parse(text);
  EXPECT_EQ(j["components"][0]["name"], "vpsc-x\xef\xbf\xbd");
}

TEST(ConsoleStatus, EveryEnumHasItsName) {
  EXPECT_STREQ(modeName(GraphView::Mode::kAuto), "auto");
  EXPECT_STREQ(modeName(GraphView::Mode::kNudge), "nudge");
  EXPECT_STREQ(modeName(GraphView::Mode::kExploration), "exploration");
  EXPECT_STREQ(gateStateName(GraphView::GateState::kWaiting), "waiting");
  EXPECT_STREQ(gateStateName(GraphView::GateState::kForwarding), "forwarding");
  EXPECT_STREQ(gateStateName(GraphView::GateState::kHolding), "holding");
  EXPECT_STREQ(gateStateName(GraphView::GateState::kLatched), "latched");
  const std::vector<std::string> solver = {"converged",      "budget_exhausted", "invalid_goal", "optimizer_failed",
                                           "collision_held", "in_collision",     "waiting",      "inputs_stale"};
  for (size_t i = 0; i < solver.size(); ++i) {
    EXPECT_EQ(solverStateName(static_cast<GraphView::SolverState>(i)), solver[i]);
  }
  EXPECT_STREQ(levelName(GraphView::Level::kOk), "ok");
  EXPECT_STREQ(levelName(GraphView::Level::kWarn), "warn");
  EXPECT_STREQ(levelName(GraphView::Level::kError), "error");
}

TEST(ConsoleStatus, TheConsolesOwnFiguresAndTheLatency) {
  ConsoleCore core = makeCore();
  Outbox out;
  core.open(1, "127.0.0.1:1", 1.0, kWall0, &out);
  core.open(2, "127.0.0.1:2", 1.0, kWall0, &out);
  core.text(1, R"({"op":"takeControl"})", 1.0, kWall0, &out);
  core.text(2, "junk", 1.0, kWall0, &out);
  core.binary(2, packet(1), 1.0, kWall0, &out);
  // Two packets published at t = 2.0 and 2.01; the safe joint commands carrying their stamps come 20 and 30
  // ms later (the second stamp twice: the other arm's command is no new sample).
  core.binary(1, packet(1), 2.0, kWall0 + 1'000'000'000, &out);
  core.binary(1, packet(2), 2.01, kWall0 + 1'010'000'000, &out);
  ASSERT_EQ(out.operator_inputs.size(), 2u);
  EXPECT_FALSE(core.safeJointCommand(kWall0, 2.015)) << "no input with that stamp was published";
  EXPECT_TRUE(core.safeJointCommand(kWall0 + 1'000'000'000, 2.02));
  EXPECT_TRUE(core.safeJointCommand(kWall0 + 1'010'000'000, 2.04));
  EXPECT_FALSE(core.safeJointCommand(kWall0 + 1'010'000'000, 2.041));
  const Json j = Json::parse(statusJson(GraphView{}, core, 2.05, kWall0));
  EXPECT_EQ(j["console"]["clients"], 2);
  EXPECT_EQ(j["console"]["controller"], 1);
  EXPECT_EQ(j["console"]["accepted"], 2);
  EXPECT_EQ(j["console"]["refused"], Json::parse(R"({"json":1,"not_controller":1})"));
  EXPECT_EQ(j["latency"]["samples"], 2);
  // The nearest rank of two: the median is the upper one (vpsc::percentile).
  EXPECT_NEAR(j["latency"]["medianMs"].get<double>(), 30.0, 1e-6);
  EXPECT_NEAR(j["latency"]["p99Ms"].get<double>(), 30.0, 1e-6);
  // Five seconds on, the samples have left the window.
  EXPECT_TRUE(Json::parse(statusJson(GraphView{}, core, 7.1, kWall0))["latency"].is_null());
}

// ---------------------------------------------------------------------------------------------------------
// Latency series, stamp matching, rates

TEST(ConsoleLatency, MedianAndP99MatchASortedReferenceOnSeededRandomData) {
  std::mt19937 rng(2112);
  std::lognormal_distribution<double> latency(std::log(0.02), 0.5);  // s: around 20 ms, a long tail
  for (int trial = 0; trial < 20; ++trial) {
    LatencySeries series;
    std::vector<double> ms;
    const int n = 1 + static_cast<int>(rng() % 1200);
    for (int i = 0; i < n; ++i) {
      const double l = latency(rng);
      ASSERT_TRUE(series.add(l, 100.0 + i * 0.004));  // 4.8 s at most: all in the window
      ms.push_back(l * 1e3);
    }
    const auto s = series.summary(100.0 + n * 0.004);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->samples, static_cast<size_t>(n));
    EXPECT_DOUBLE_EQ(s->median_ms, reference(ms, 0.5)) << n;
    EXPECT_DOUBLE_EQ(s->p99_ms, reference(ms, 0.99)) << n;
  }
}

TEST(ConsoleLatency, TheWindowIsFiveSecondsAndMemoryIsBounded) {
  LatencySeries series;
  EXPECT_FALSE(series.summary(0.0).has_value());
  series.add(0.100, 10.0);
  series.add(0.010, 12.0);
  series.add(0.020, 14.0);
  EXPECT_EQ(series.summary(14.0)->samples, 3u);
  EXPECT_EQ(series.summary(15.5)->samples, 2u) << "the sample of t = 10 is over 5 s old at 15.5";
  EXPECT_DOUBLE_EQ(series.summary(15.5)->median_ms, 20.0);
  EXPECT_FALSE(series.summary(19.5).has_value());
  EXPECT_FALSE(series.add(-0.001, 20.0));
  EXPECT_FALSE(series.add(std::nan(""), 20.0));
  // A flood within the window keeps the newest kMaxSamples.
  LatencySeries flood;
  for (size_t i = 0; i < LatencySeries::kMaxSamples + 500; ++i) flood.add(i < 500 ? 1.0 : 0.001, 50.0);
  EXPECT_EQ(flood.size(), LatencySeries::kMaxSamples);
  EXPECT_DOUBLE_EQ(flood.summary(50.0)->p99_ms, 1.0) << "the 500 oldest (1 s each) were dropped";
  EXPECT_THROW(LatencySeries(0.0), std::invalid_argument);
}

TEST(ConsoleLatency, AStampMatchesOnceWithinFiveSeconds) {
  SourceStampTracker t;
  t.record(1000, 1.0);
  t.record(2000, 1.5);
  t.record(1000, 1.6);  // the same stamp again keeps its first receipt
  EXPECT_FALSE(t.match(3000, 1.7).has_value());
  ASSERT_TRUE(t.match(1000, 1.7).has_value());
  EXPECT_NEAR(*t.match(2000, 1.75), 0.25, 1e-12);
  EXPECT_FALSE(t.match(1000, 1.8).has_value()) << "the first match only";
  t.record(4000, 2.0);
  EXPECT_FALSE(t.match(4000, 7.0).has_value()) << "older than 5 s: dropped";
  t.record(5000, 7.0);
  EXPECT_LE(t.size(), 2u);
  // Bounded whatever comes.
  for (int64_t i = 0; i < static_cast<int64_t>(SourceStampTracker::kMaxStamps) * 3; ++i) t.record(i * 7, 8.0);
  EXPECT_EQ(t.size(), SourceStampTracker::kMaxStamps);
  EXPECT_FALSE(t.match(0, 8.0).has_value()) << "the oldest were dropped";
  EXPECT_TRUE(t.match((static_cast<int64_t>(SourceStampTracker::kMaxStamps) * 3 - 1) * 7, 8.0).has_value());
}

TEST(ConsoleLatency, EventRateOverItsWindow) {
  EventRate rate;
  EXPECT_EQ(rate.rateHz(0.0), 0.0);
  for (int i = 0; i < 90; ++i) rate.add(i / 30.0);
  EXPECT_NEAR(rate.rateHz(89 / 30.0), 30.0, 1e-9);
  EXPECT_NEAR(rate.rateHz(4.0), 30.0, 1e-9) << "a stopped stream keeps its rate while its frames are in the window";
  EXPECT_EQ(rate.rateHz(10.0), 0.0);
  EventRate once;
  once.add(1.0);
  EXPECT_EQ(once.rateHz(1.0), 0.0);
}

// ---------------------------------------------------------------------------------------------------------
// The camera frame

TEST(ConsoleCameraFrame, TheLayoutIsTheDocumentedOne) {
  CameraFrameHeader h;
  h.capture_stamp_ns = 0x0102030405060708;
  h.receive_ns = 0x1112131415161718;
  h.send_ns = 0x2122232425262728;
  h.width = 1280;
  h.height = 720;
  const uint8_t jpeg[] = {0xff, 0xd8, 0xff, 0xd9};
  const std::string f = encodeCameraFrame(h, jpeg, sizeof jpeg);
  ASSERT_EQ(f.size(), 48u);
  const auto u8 = [&](size_t i) { return static_cast<uint8_t>(f[i]); };
  EXPECT_EQ(f.substr(0, 4), "VPCF");
  EXPECT_EQ(std::vector<uint8_t>({u8(4), u8(5), u8(6), u8(7)}), std::vector<uint8_t>({1, 0, 0, 0}));
  EXPECT_EQ(u8(8), 0x08);
  EXPECT_EQ(u8(15), 0x01);
  EXPECT_EQ(u8(16), 0x18);
  EXPECT_EQ(u8(24), 0x28);
  EXPECT_EQ(u8(31), 0x21);
  EXPECT_EQ(u8(32) | (u8(33) << 8), 1280);
  EXPECT_EQ(u8(36) | (u8(37) << 8), 720);
  EXPECT_EQ(u8(40), 4);
  EXPECT_EQ(u8(41) | u8(42) | u8(43), 0);
  EXPECT_EQ(std::memcmp(f.data() + 44, jpeg, 4), 0);
}

TEST(ConsoleCameraFrame, RoundTripAndTheSendTimeStampedPerClient) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    CameraFrameHeader h;
    h.capture_stamp_ns = static_cast<int64_t>(rng()) << 28;
    h.receive_ns = h.capture_stamp_ns + static_cast<int64_t>(rng() % 100000000);
    h.send_ns = -1;  // a negative time survives too (int64)
    h.width = static_cast<uint32_t>(rng() % 4000);
    h.height = static_cast<uint32_t>(rng() % 3000);
    std::string jpeg(rng() % 5000, '\0');
    for (char& c : jpeg) c = static_cast<char>(rng());
    std::string f = encodeCameraFrame(h, reinterpret_cast<const uint8_t*>(jpeg.data()), jpeg.size());
    setCameraFrameSendTime(&f, h.receive_ns + 5);
    CameraFrameHeader back;
    std::string jpeg_back;
    ASSERT_TRUE(decodeCameraFrame(reinterpret_cast<const uint8_t*>(f.data()), f.size(), &back, &jpeg_back));
    EXPECT_EQ(back.capture_stamp_ns, h.capture_stamp_ns);
    EXPECT_EQ(back.receive_ns, h.receive_ns);
    EXPECT_EQ(back.send_ns, h.receive_ns + 5);
    EXPECT_EQ(back.width, h.width);
    EXPECT_EQ(back.height, h.height);
    EXPECT_EQ(jpeg_back, jpeg);
  }
  std::string not_a_frame = "hello";
  EXPECT_THROW(setCameraFrameSendTime(&not_a_frame, 1), std::invalid_argument);
  EXPECT_THROW(encodeCameraFrame(CameraFrameHeader{}, nullptr, 3), std::invalid_argument);
}

TEST(ConsoleCameraFrame, TheDecoderRefusesWhatIsNotAFrame) {
  const uint8_t jpeg[] = {1, 2, 3};
  const std::string good = encodeCameraFrame(CameraFrameHeader{}, jpeg, 3);
  const auto refused = [](std::string f, const std::string& why_holds) {
    CameraFrameHeader h;
    h.width = 99;
    std::string jpeg_out = "untouched", why;
    EXPECT_FALSE(decodeCameraFrame(reinterpret_cast<const uint8_t*>(f.data()), f.size(), &h, &jpeg_out, &why));
    EXPECT_NE(why.find(why_holds), std::string::npos) << why;
    EXPECT_EQ(h.width, 99u);
    EXPECT_EQ(jpeg_out, "untouched");
  };
  refused(good.substr(0, 43), "shorter than the 44-byte header");
  refused("XPCF" + good.substr(4), "magic");
  std::string v2 = good;
  v2[4] = 2;
  refused(v2, "version 2");
  refused(good + "x", "JPEG length 3");
  refused(good.substr(0, 46), "JPEG length 3");
}
