// The operator-view video keeps real time when rendering falls behind (solver/camera/video_pacer.hpp).
#include <gtest/gtest.h>

#include "video_pacer.hpp"

using vpsc::camera::VideoPacer;

namespace {

/// Frames written for renders at times t (s): each render's fill plus the frame itself.
long writtenFor(VideoPacer& pacer, double from_s, double to_s, double render_period_s) {
  long written = 0;
  for (double t = from_s; t <= to_s + 1e-9; t += render_period_s) written += pacer.fillBefore(t) + 1;
  return written;
}

}  // namespace

TEST(VideoPacer, RenderingAtTheRateWritesEachFrameOnce) {
  VideoPacer pacer(30.0, 2.0);
  long fills = 0;
  for (int k = 0; k < 300; ++k) fills += pacer.fillBefore(5.0 + k / 30.0);
  EXPECT_EQ(fills, 0);
  EXPECT_EQ(pacer.written(), 300);
}

TEST(VideoPacer, SlowRenderingStillGivesAVideoAsLongAsTheRun) {
  // Found under load: the demo's camera rendered 7 frames in 5 s (0.7 s apart) and the video, which
  // repeated each frame at most 10 times, was 70 frames (2.3 s) long. Now it is the run's length.
  VideoPacer pacer(30.0, 2.0);
  const long written = writtenFor(pacer, 0.0, 4.9, 0.7);
  EXPECT_EQ(written, 148);  // 4.9 s at 30 Hz, and the last frame
  EXPECT_EQ(pacer.cut(), 0);
  // Uneven renders too: the video's length follows the clock, not the render count.
  VideoPacer uneven(30.0, 2.0);
  double t = 0.0;
  for (double gap : {0.01, 0.3, 0.05, 1.2, 0.033, 0.5}) {
    uneven.fillBefore(t);
    t += gap;
  }
  uneven.fillBefore(t);
  EXPECT_EQ(uneven.written(), 1 + static_cast<long>(t * 30.0 + 1e-9));
}

TEST(VideoPacer, AGapLongerThanTheFillLimitIsCutNotFrozen) {
  VideoPacer pacer(30.0, 2.0);
  writtenFor(pacer, 0.0, 1.0, 1.0 / 30.0);
  const long before = pacer.written();
  // 60 s without a frame (no joint states): 2 s of the previous frame, the rest cut.
  EXPECT_EQ(pacer.fillBefore(61.0), 60);
  EXPECT_EQ(pacer.cut(), 30 * 60 - 60 - 1);
  // Then real time again from there.
  EXPECT_EQ(pacer.fillBefore(61.0 + 1.0 / 30.0), 0);
  EXPECT_EQ(pacer.written(), before + 60 + 2);
}

TEST(VideoPacer, TheLastFrameStandsUntilTheCameraStops) {
  VideoPacer pacer(30.0, 2.0);
  EXPECT_EQ(pacer.finish(1.0), 0) << "no frame, no video";
  writtenFor(pacer, 0.0, 1.0, 0.5);  // frames at 0, 0.5 and 1 s
  EXPECT_EQ(pacer.written(), 31);
  EXPECT_EQ(pacer.finish(1.5), 14);
  EXPECT_EQ(pacer.written(), 45);  // 1.5 s at 30 Hz
}

TEST(VideoPacer, TimeTheCameraShowedNothingIsCutNotFilled) {
  // Review: a gap in which the camera rendered nothing because the joint states were stale was filled with
  // a still the live stream never showed.
  VideoPacer pacer(30.0, 2.0);
  writtenFor(pacer, 0.0, 1.0, 1.0 / 30.0);
  const long before = pacer.written();
  pacer.pause(1.2);                     // stale from 1.2 s on
  pacer.pause(1.5);                     // (a pause lasts until the next frame)
  EXPECT_EQ(pacer.fillBefore(2.5), 5);  // the last frame until 1.2 s, then the new one
  EXPECT_EQ(pacer.written(), before + 6);
  EXPECT_EQ(pacer.cut(), 39);  // 1.2 s to 2.5 s at 30 Hz is cut
  EXPECT_EQ(pacer.fillBefore(2.5 + 1.0 / 30.0), 0) << "real time again from the new frame";
  VideoPacer ending(30.0, 2.0);
  writtenFor(ending, 0.0, 1.0, 1.0 / 30.0);
  ending.pause(1.1);
  EXPECT_EQ(ending.finish(5.0), 2) << "a video ending in a pause ends where the camera stopped showing";
}
