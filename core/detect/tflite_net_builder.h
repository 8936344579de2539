#pragma once
// Builds an OpenCV 4.6 dnn network, layer by layer, from a TFLite model: OpenCV 4.6 reads no
// TFLite, but it runs every operator the MediaPipe hand models use. TFLite is NHWC; OpenCV is
// NCHW, so 4-D tensors are kept NCHW inside the net and permuted back only where a RESHAPE
// flattens them (the palm detector's heads).
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "detect/tflite_model.h"

namespace hocap::detect {

struct TfliteNet {
  cv::dnn::Net net;
  std::vector<std::string> outputNames;  // the layers giving the model's outputs, in its order
  std::vector<std::vector<int>> outputShapes;  // TFLite shapes of those outputs
  std::vector<int> inputShape;  // TFLite shape of the single input, NHWC
  std::filesystem::path file;   // the model's, for errors of the models built on it
};

// Throws io::FormatError naming the model file and the operator that it cannot express, or
// whose inputs, shapes, options or constants do not fit together.
TfliteNet buildTfliteNet(const TfliteModel& model);

}  // namespace hocap::detect
