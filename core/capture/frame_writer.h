#pragma once
// A bag's image messages as HO-Cap frame files: colour as JPEG (a JPEG the camera already
// compressed is passed through byte for byte: re-encoding would lose quality and time),
// depth as uint16 PNG in millimetres from 16UC1 (mm) or 32FC1 (m).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "capture/bag_reader.h"

namespace hocap::capture {

// `where` names bag, topic and time in errors (BagError): an unknown encoding, pixel data
// shorter than its size says, a compressed image that does not decode.
cv::Mat colorImage(const BagImage& image, const std::string& where);     // CV_8UC3 BGR
cv::Mat depthMillimetres(const BagImage& image, const std::string& where);  // CV_16UC1
// passthrough false: decode and re-encode a compressed JPEG too (what a script through
// cv_bridge does; the import benchmark's baseline).
std::vector<unsigned char> colorJpeg(const BagImage& image, const std::string& where, bool passthrough = true, int quality = 95);
std::vector<unsigned char> depthPng(const BagImage& image, const std::string& where);
// The same file through OpenCV's PNG writer (the import benchmark's baseline).
std::vector<unsigned char> depthPngOpenCv(const BagImage& image, const std::string& where);
// The colour size without decoding: the message's own for raw images, the JPEG frame header's
// for compressed ones.
cv::Size colorSize(const BagImage& image, const std::string& where);

}  // namespace hocap::capture
