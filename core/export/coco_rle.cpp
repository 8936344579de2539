#include "export/coco_rle.h"

#include <stdexcept>

namespace hocap::exporting {

CocoRle encodeRle(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  CocoRle rle{mask.rows, mask.cols, {}};
  bool inside = false;
  std::uint32_t run = 0;
  for (int x = 0; x < mask.cols; ++x)
    for (int y = 0; y < mask.rows; ++y) {
      const bool v = mask.at<std::uint8_t>(y, x) != 0;
      if (v != inside) {
        rle.counts.push_back(run);
        run = 0;
        inside = v;
      }
      ++run;
    }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat decodeRle(const CocoRle& rle) {
  cv::Mat m(rle.height, rle.width, CV_8UC1, cv::Scalar(0));
  const std::uint64_t n = static_cast<std::uint64_t>(rle.height) * static_cast<std::uint64_t>(rle.width);
  std::uint64_t at = 0;
  bool inside = false;
  for (const auto c : rle.counts) {
    if (at + c > n) throw std::invalid_argument("RLE runs exceed the mask size");
    if (inside)
      for (std::uint64_t i = at; i < at + c; ++i) m.at<std::uint8_t>(static_cast<int>(i % static_cast<std::uint64_t>(rle.height)), static_cast<int>(i / static_cast<std::uint64_t>(rle.height))) = 1;
    at += c;
    inside = !inside;
  }
  if (at != n) throw std::invalid_argument("RLE runs do not cover the mask");
  return m;
}

// pycocotools' rleToString.
std::string compressRleCounts(const std::vector<std::uint32_t>& counts) {
  std::string s;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    long long x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      long long c = x & 0x1f;
      x >>= 5;  // arithmetic: a negative difference keeps its sign bits
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

// pycocotools' rleFrString.
std::vector<std::uint32_t> decompressRleCounts(const std::string& text) {
  std::vector<std::uint32_t> counts;
  std::size_t p = 0;
  while (p < text.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size()) throw std::invalid_argument("RLE string ends inside a run");
      const long long c = static_cast<long long>(text[p]) - 48;
      if (c < 0 || c > 63) throw std::invalid_argument("RLE string holds a character out of range");
      x |= (c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -1LL << (5 * k);
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > 0xffffffffLL) throw std::invalid_argument("RLE run out of range");
    counts.push_back(static_cast<std::uint32_t>(x));
  }
  return counts;
}

std::uint64_t rleArea(const CocoRle& rle) {
  std::uint64_t a = 0;
  for (std::size_t i = 1; i < rle.counts.size(); i += 2) a += rle.counts[i];
  return a;
}

}  // namespace hocap::exporting
