// Camera images as they travel on vpsc/camera/image (vpsc_msgs::Image), checked on the way in and out.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace vpsc::camera {

/// The image a message describes, as an OpenCV matrix viewing the message's bytes (no copy; valid while
/// they are): CV_8UC1 for "mono8", CV_8UC3 BGR for "bgr8" (an "rgb8" image is converted, so copied). On a
/// bad message (an unknown encoding, a zero or oversized dimension, a step too small, data not step * height
/// bytes) returns an empty matrix and says why in *error.
cv::Mat imageFromMessage(uint32_t width, uint32_t height, const std::string& encoding, uint32_t step,
                         const uint8_t* data, size_t size, std::string* error);

/// "mono8" or "bgr8" for an 8-bit 1- or 3-channel matrix; "" otherwise.
std::string encodingOf(const cv::Mat& image);

}  // namespace vpsc::camera
