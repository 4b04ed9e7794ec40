#include "image.hpp"

#include <opencv2/imgproc.hpp>

namespace vpsc::camera {

cv::Mat imageFromMessage(uint32_t width, uint32_t height, const std::string& encoding, uint32_t step,
                         const uint8_t* data, size_t size, std::string* error) {
  int channels = 0;
  if (encoding == "mono8") channels = 1;
  if (encoding == "bgr8" || encoding == "rgb8") channels = 3;
  const std::string what =
      "image " + std::to_string(width) + "x" + std::to_string(height) + " '" + encoding + "'";
  if (channels == 0) {
    *error = what + ": unknown encoding (valid: mono8, bgr8, rgb8)";
    return {};
  }
  if (width == 0 || height == 0 || width > 8192 || height > 8192) {
    *error = what + ": width and height must be 1-8192 px";
    return {};
  }
  if (step < width * static_cast<uint32_t>(channels)) {
    *error = what + ": step " + std::to_string(step) + " is shorter than a row (" +
             std::to_string(width * channels) + " bytes)";
    return {};
  }
  if (size != static_cast<size_t>(step) * height) {
    *error = what + ": " + std::to_string(size) + " bytes of data, step * height is " +
             std::to_string(static_cast<size_t>(step) * height);
    return {};
  }
  cv::Mat view(static_cast<int>(height), static_cast<int>(width), channels == 1 ? CV_8UC1 : CV_8UC3,
               const_cast<uint8_t*>(data), step);
  if (encoding == "rgb8") {
    cv::Mat bgr;
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }
  return view;
}

std::string encodingOf(const cv::Mat& image) {
  if (image.depth() != CV_8U) return "";
  return image.channels() == 1 ? "mono8" : image.channels() == 3 ? "bgr8" : "";
}

}  // namespace vpsc::camera
