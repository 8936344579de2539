#pragma once
// COCO's run-length encoding of a binary mask, byte for byte as pycocotools' mask.encode
// writes it: runs over the mask in column-major order (down each column, columns left to
// right), starting with a run of zeros (possibly of length 0); the compressed form stores the
// runs as a string (each run less the one two before it, 5 bits a character, offset 48).
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace hocap::exporting {

struct CocoRle {
  int height = 0;
  int width = 0;
  std::vector<std::uint32_t> counts;  // uncompressed runs
};

CocoRle encodeRle(const cv::Mat& mask);                // CV_8UC1, non-zero = inside
cv::Mat decodeRle(const CocoRle& rle);                 // CV_8UC1 0/1; throws if the runs do not fill h*w
std::string compressRleCounts(const std::vector<std::uint32_t>& counts);
std::vector<std::uint32_t> decompressRleCounts(const std::string& text);  // throws std::invalid_argument
std::uint64_t rleArea(const CocoRle& rle);             // inside pixels

}  // namespace hocap::exporting
