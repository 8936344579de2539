#pragma once
// 16-bit greyscale PNG of a depth image, written by us around libdeflate: OpenCV's PNG writer
// (libpng with adaptive row filters and zlib) takes ~10 ms for a 640x480 depth image, this
// ~4 ms, which is what lets a bag import of 8 cameras keep up with 30 fps on two cores.
// One fixed row filter (Sub: depth changes little from pixel to pixel), deflate level 1.
#include <opencv2/core.hpp>
#include <vector>

namespace hocap::io {

std::vector<unsigned char> encodeDepthPng(const cv::Mat& depthMm);  // CV_16UC1; any reader decodes it

}  // namespace hocap::io
