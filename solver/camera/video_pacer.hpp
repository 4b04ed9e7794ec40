// Real time in a recorded video whose frames are rendered at an uneven rate: a renderer that falls behind
// its rate (a busy machine) still gives a video as long as the run, because each gap is filled with the
// frame the viewer saw during it -- the previous one. A gap longer than max_fill_s (a stopped process) is
// cut instead, and so is the time the camera showed nothing (pause(): stale joint states): the video skips
// it rather than showing a still the live stream did not.
#pragma once

#include <algorithm>
#include <cmath>

namespace vpsc::camera {

class VideoPacer {
 public:
  VideoPacer(double rate_hz, double max_fill_s)
      : rate_hz_(rate_hz), max_fill_(std::max(0L, std::lround(max_fill_s * rate_hz))) {}

  /// A new frame rendered at t_s (any monotonic clock, s): how many times the previous frame must be
  /// written before it. The caller writes those, then the new frame.
  long fillBefore(double t_s) {
    if (written_ == 0) {
      start_s_ = t_s;
      written_ = 1;
      return 0;
    }
    long fill;
    if (paused_) {  // the previous frame stood until the pause; from there to now is cut
      fill = fillTo(pause_s_);
      const long due = static_cast<long>(std::floor((t_s - start_s_) * rate_hz_ + 1e-9)) - cut_;
      cut_ += std::max(0L, due - written_);
      paused_ = false;
    } else {
      fill = fillTo(t_s);
    }
    ++written_;
    return fill;
  }
  /// The camera shows nothing from t_s on (until the next frame).
  void pause(double t_s) {
    if (written_ == 0 || paused_) return;
    paused_ = true;
    pause_s_ = t_s;
  }
  /// The video ends at t_s (the camera stops): how many times its last frame must be written to reach it.
  long finish(double t_s) { return written_ == 0 ? 0 : fillTo(paused_ ? pause_s_ : t_s); }
  /// Frames written so far (fills and new frames).
  long written() const { return written_; }
  /// Frames' worth of real time cut from gaps longer than max_fill_s.
  long cut() const { return cut_; }

 private:
  /// The frames the video should hold before t_s, from its first frame's time: those missing, at most
  /// max_fill_ (the rest is cut).
  long fillTo(double t_s) {
    long due = static_cast<long>(std::floor((t_s - start_s_) * rate_hz_ + 1e-9)) - cut_;
    if (due - written_ > max_fill_) {
      cut_ += due - written_ - max_fill_;
      due = written_ + max_fill_;
    }
    const long fill = std::max(0L, due - written_);
    written_ += fill;
    return fill;
  }

  double rate_hz_;
  long max_fill_;
  double start_s_ = 0.0, pause_s_ = 0.0;
  bool paused_ = false;
  long written_ = 0, cut_ = 0;
};

}  // namespace vpsc::camera
